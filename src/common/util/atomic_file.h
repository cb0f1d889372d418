// Output files that appear whole or not at all: data goes to a temporary name in the same
// directory and is renamed over the final name on Commit(), so a failed or interrupted run never
// leaves half a file (interface.md: "leaves no output file behind").
#pragma once

#include <string>

namespace setmpi {

// One output file in progress. The writer opens TempPath() itself, writes, closes, and calls
// Commit(); if Commit() is never reached (an exception, an early return) the destructor removes
// the temporary file. While in progress the temporary's absolute path sits in a fixed-size global
// registry so that RemovePendingTempFiles() can delete it from a signal handler.
class AtomicFile {
public:
    // Does not create anything on disk. The temporary is "<finalPath>.tmp.<pid>.<n>".
    explicit AtomicFile(std::string finalPath);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& FinalPath() const { return finalPath_; }
    const std::string& TempPath() const { return tempPath_; }
    bool Committed() const { return committed_; }

    // rename(2) of the temporary over the final name. On failure removes the temporary and throws
    // RuntimeFailure naming the final path and strerror. Calling it twice is a no-op.
    void Commit();
    // Removes the temporary now (no-op after Commit()).
    void Abandon() noexcept;

private:
    std::string finalPath_;
    std::string tempPath_;
    int slot_ = -1;  // registry slot, -1 when the registry was full
    bool committed_ = false;
    bool done_ = false;
};

// unlink(2)s every temporary file of an AtomicFile not yet committed or abandoned. Uses only
// atomics and unlink, so it may be called from a signal handler (e.g. SIGINT before _exit).
// Covers at most kMaxPendingTempFiles files at once, paths up to 4095 bytes.
void RemovePendingTempFiles() noexcept;

inline constexpr int kMaxPendingTempFiles = 64;

}  // namespace setmpi
