// Scene file entry points: reading a file whole and choosing the loader by extension.
#include "common/scene/loaders.h"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "common/util/errors.h"
#include "common/scene/nff_text.h"

namespace setmpi {

bool TryReadFile(const std::string& path, std::string& text, std::string& error) {
    text.clear();
    errno = 0;
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                         &std::fclose);
    if (!file) {
        error = std::strerror(errno != 0 ? errno : ENOENT);
        return false;
    }
    // fopen accepts a directory; the first read fails with EISDIR, reported the same way.
    char buffer[1 << 16];
    for (;;) {
        size_t n = std::fread(buffer, 1, sizeof buffer, file.get());
        text.append(buffer, n);
        if (n < sizeof buffer) {
            if (std::ferror(file.get())) {
                error = std::strerror(errno != 0 ? errno : EIO);
                return false;
            }
            return true;
        }
    }
}

std::string ReadSceneFile(const std::string& path) {
    std::string text;
    std::string error;
    if (!TryReadFile(path, text, error)) {
        throw InputError(path, 0, "cannot open: " + error);
    }
    return text;
}

SceneDesc LoadNff(const std::string& path) { return ParseNff(ReadSceneFile(path), path); }

SceneDesc LoadScene(const std::string& path) {
    size_t slash = path.find_last_of('/');
    size_t dot = path.find_last_of('.');
    std::string ext;
    if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) {
        ext = path.substr(dot);
    }
    std::string lower = ext;
    for (char& c : lower) {
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    if (lower == ".nff") {
        return LoadNff(path);
    }
    if (lower == ".obj") {
        return LoadObj(path);
    }
    throw InputError(path, 0,
                     "unknown scene format " +
                         (ext.empty() ? std::string("(no extension)") : QuoteToken(ext)) +
                         ", expected .nff or .obj");
}

}  // namespace setmpi
