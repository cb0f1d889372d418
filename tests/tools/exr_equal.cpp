// exr_equal A.exr B.exr [CHANNEL...]: exit 0 when the two images have the same size and the
// named channels (all of A's by default) hold bit-identical pixel data; 1 with the first
// difference otherwise. The header attributes (rank count, options) may differ: they are not
// compared. For the CLI tests' "bit-identical pixels" checks.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "common/image/exr_io.h"

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: exr_equal A.exr B.exr [CHANNEL...]\n");
        return 2;
    }
    try {
        const setmpi::ExrImage a = setmpi::ReadExr(argv[1]), b = setmpi::ReadExr(argv[2]);
        if (a.image.width != b.image.width || a.image.height != b.image.height) {
            std::printf("sizes differ: %dx%d and %dx%d\n", a.image.width, a.image.height,
                        b.image.width, b.image.height);
            return 1;
        }
        std::vector<std::string> names(argv + 3, argv + argc);
        if (names.empty()) names = a.image.channelNames;
        for (const std::string& name : names) {
            const int ca = a.image.ChannelIndex(name), cb = b.image.ChannelIndex(name);
            if (ca < 0 || cb < 0) {
                std::printf("channel %s missing in %s\n", name.c_str(), ca < 0 ? argv[1] : argv[2]);
                return 1;
            }
            const size_t n = a.image.NumPixels();
            for (size_t p = 0; p < n; ++p) {
                const float x = a.image.data[p * size_t(a.image.NumChannels()) + size_t(ca)];
                const float y = b.image.data[p * size_t(b.image.NumChannels()) + size_t(cb)];
                if (std::memcmp(&x, &y, sizeof x) != 0) {
                    std::printf("channel %s differs at pixel %zu: %.9g and %.9g\n", name.c_str(), p, x, y);
                    return 1;
                }
            }
        }
        std::printf("equal: %zu channel(s) of %dx%d\n", names.size(), a.image.width, a.image.height);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "exr_equal: %s\n", e.what());
        return 2;
    }
}
