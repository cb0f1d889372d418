#include "common/util/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "common/util/errors.h"

namespace setmpi {

namespace {

// The registry lives in static storage so that a signal handler touches no heap and no lock.
// A slot's state: 0 free, 1 claimed (path being written or cleared), 2 holds a live path.
constexpr std::size_t kPathCapacity = 4096;
struct PendingSlot {
    std::atomic<int> state{0};
    char path[kPathCapacity];
};
PendingSlot gPending[kMaxPendingTempFiles];
std::atomic<unsigned> gSequence{0};

int RegisterPending(const std::string& absolutePath) {
    if (absolutePath.size() >= kPathCapacity) return -1;
    for (int i = 0; i < kMaxPendingTempFiles; ++i) {
        int expected = 0;
        if (gPending[i].state.compare_exchange_strong(expected, 1, std::memory_order_acquire)) {
            std::memcpy(gPending[i].path, absolutePath.c_str(), absolutePath.size() + 1);
            gPending[i].state.store(2, std::memory_order_release);
            return i;
        }
    }
    return -1;
}

void UnregisterPending(int slot) {
    if (slot < 0) return;
    gPending[slot].state.store(1, std::memory_order_relaxed);
    gPending[slot].path[0] = '\0';
    gPending[slot].state.store(0, std::memory_order_release);
}

std::string AbsoluteOrSame(const std::string& path) {
    // The registry holds absolute paths: a handler must find the file even after a chdir.
    std::error_code ec;
    std::filesystem::path abs = std::filesystem::absolute(path, ec);
    return ec ? path : abs.string();
}

}  // namespace

AtomicFile::AtomicFile(std::string finalPath) : finalPath_(std::move(finalPath)) {
    unsigned seq = gSequence.fetch_add(1, std::memory_order_relaxed);
    tempPath_ = finalPath_ + ".tmp." + std::to_string(static_cast<long>(::getpid())) + "." +
                std::to_string(seq);
    slot_ = RegisterPending(AbsoluteOrSame(tempPath_));
}

AtomicFile::~AtomicFile() { Abandon(); }

void AtomicFile::Commit() {
    if (done_) return;
    if (std::rename(tempPath_.c_str(), finalPath_.c_str()) != 0) {
        int err = errno;
        Abandon();
        throw RuntimeFailure(finalPath_ + ": cannot move the finished file into place: " +
                             std::strerror(err));
    }
    committed_ = true;
    done_ = true;
    UnregisterPending(slot_);
    slot_ = -1;
}

void AtomicFile::Abandon() noexcept {
    if (done_) return;
    ::unlink(tempPath_.c_str());  // ENOENT (never created, or removed by a handler) is fine
    done_ = true;
    UnregisterPending(slot_);
    slot_ = -1;
}

void RemovePendingTempFiles() noexcept {
    for (int i = 0; i < kMaxPendingTempFiles; ++i) {
        if (gPending[i].state.load(std::memory_order_acquire) == 2) ::unlink(gPending[i].path);
    }
}

}  // namespace setmpi
