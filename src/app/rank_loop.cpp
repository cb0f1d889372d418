#include "app/rank_loop.h"

#include <sched.h>
#include <sys/prctl.h>
#include <sys/resource.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <string>
#include <thread>

#include "common/util/errors.h"
#include "common/util/interrupt.h"

namespace setmpi {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

double ThreadCpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double CpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void ApplyRankScheduling(const DistributedOptions& dist) {
    const sched_param none{};
    sched_setscheduler(0, dist.schedBatch ? SCHED_BATCH : SCHED_OTHER, &none);
}

RankLoop::RankLoop(Router& router, const DistributedOptions& dist, int rank) : dist_(dist) {
    if (dist.fault != FaultKind::kNone && dist.faultRank == rank) {
        router.afterSend = [this](uint64_t sends) {
            if (sends != dist_.faultAfterSends) return;
            if (dist_.fault == FaultKind::kKill) raise(SIGKILL);
            hung_ = true;
        };
    }
}

void RankLoop::Run(Node& node) {
    prctl(PR_SET_TIMERSLACK, 1000UL);  // 1 us: short sleeps stay short
    auto lastActivity = Clock::now();
    // --backoff: the default 50 to 500 us (DistributedOptions) took the least CPU at about the
    // wall time of shorter sleeps once the PUs prefetched (docs/bench-mpi-backoff.md); the first
    // sleeps after a step of work are where a waiting rank spends its CPU, longer ones cost
    // wall time.
    const std::chrono::microseconds kMinBackoff(dist_.backoffMinUs),
        kMaxBackoff(dist_.backoffMaxUs);
    std::chrono::microseconds backoff = kMinBackoff;
    while (!node.Stopped()) {
        if (hung_) {
            // --fault hang: stop answering, and wait to be torn down.
            for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
        }
        if (Interrupted()) throw Interruption("interrupted: no output written");
        const auto s0 = Clock::now();
        const double c0 = ThreadCpuSeconds();
        if (node.Step()) {
            busyCpu_ += ThreadCpuSeconds() - c0;
            const auto s1 = Clock::now();
            busy_ += Seconds(s1 - s0);
            lastActivity = s1;
            backoff = kMinBackoff;
            continue;
        }
        const auto now = Clock::now();
        if (Seconds(now - lastActivity) > dist_.timeoutSeconds) {
            const std::string what = node.WaitingFor();
            if (!what.empty()) {
                char secs[32];
                std::snprintf(secs, sizeof secs, "%g", dist_.timeoutSeconds);
                throw RuntimeFailure(std::string("watchdog: no message for ") + secs +
                                     " s (--timeout) while waiting for " + what);
            }
        }
        std::this_thread::sleep_for(backoff);
        backoff = std::min(2 * backoff, kMaxBackoff);
    }
}

}  // namespace setmpi
