// A progress bar on stderr with rays per second and time left. A background thread redraws it
// a few times a second; it stays silent for renders shorter than a second.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

namespace setmpi {

class ProgressBar {
public:
    // `total` work units (rows), `enabled` false makes every call a no-op.
    ProgressBar(uint64_t total, bool enabled, const char* label);
    ~ProgressBar();
    void Advance(uint64_t units, uint64_t rays) {
        done_.fetch_add(units, std::memory_order_relaxed);
        rays_.fetch_add(rays, std::memory_order_relaxed);
    }
    void Finish();

private:
    void Loop();
    void Draw(bool final);

    uint64_t total_;
    bool enabled_;
    const char* label_;
    std::atomic<uint64_t> done_{0}, rays_{0};
    std::chrono::steady_clock::time_point start_;
    bool drawn_ = false;
    bool stop_ = false;
    std::mutex mutex_;
    std::condition_variable cv_;
    std::thread thread_;
};

}  // namespace setmpi
