#include "common/util/progress.h"

#include <cstdio>

namespace setmpi {

ProgressBar::ProgressBar(uint64_t total, bool enabled, const char* label)
    : total_(total), enabled_(enabled && total > 0), label_(label),
      start_(std::chrono::steady_clock::now()) {
    if (enabled_) thread_ = std::thread([this] { Loop(); });
}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Finish() {
    if (!enabled_) return;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stop_) return;
        stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
    if (drawn_) Draw(true);
}

void ProgressBar::Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
        cv_.wait_for(lock, std::chrono::milliseconds(250));
        if (stop_) break;
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        if (elapsed >= 1.0) Draw(false);
    }
}

void ProgressBar::Draw(bool final) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const uint64_t done = done_.load(std::memory_order_relaxed);
    const double frac = total_ ? double(done) / double(total_) : 1.0;
    const double rate = elapsed > 0 ? double(rays_.load(std::memory_order_relaxed)) / elapsed : 0;
    const double left = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
    constexpr int kWidth = 30;
    char bar[kWidth + 1];
    const int filled = int(frac * kWidth);
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kWidth] = 0;
    std::fprintf(stderr, "\r%s [%s] %5.1f%%  %.2f Mrays/s  %s %.0fs ", label_, bar, 100.0 * frac,
                 rate * 1e-6, final ? "took" : "left", final ? elapsed : left);
    if (final) std::fprintf(stderr, "\n");
    std::fflush(stderr);
    drawn_ = true;
}

}  // namespace setmpi
