// The loop every rank of a distributed run goes through (src/app/run_distributed.cpp): step
// the rank's Node while there is work; otherwise sleep, a little longer each time (--backoff),
// so a waiting rank leaves the processor to the working ones (Open MPI's blocking waits poll).
// It carries the trace phase's watchdog (--timeout: no message while waiting) and the fault
// injection of the tests (--fault kill or hang after a rank's N-th send).
#pragma once

#include <chrono>

#include "app/node.h"
#include "dist/dist_settings.h"
#include "dist/router.h"

namespace setmpi {

// The CPU time of the calling thread, and of the whole process, in seconds.
double ThreadCpuSeconds();
double CpuSeconds();

// --sched-policy: the calling process's policy, SCHED_BATCH or SCHED_OTHER, for its threads and
// those it starts later. Best effort: a refused change alters no result, only the timing.
void ApplyRankScheduling(const DistributedOptions& dist);

class RankLoop {
public:
    // Installs --fault on `router` when it names `rank`; the loop must outlive the router's
    // last send.
    RankLoop(Router& router, const DistributedOptions& dist, int rank);
    // Steps `node` until it stops. Throws Interruption on Ctrl-C and RuntimeFailure when it
    // waits longer than --timeout with no message, naming what it waits for.
    void Run(Node& node);
    // Wall and CPU time spent in steps that did something; the rest went to waiting.
    double BusySeconds() const { return busy_; }
    double BusyCpuSeconds() const { return busyCpu_; }

private:
    const DistributedOptions& dist_;
    bool hung_ = false;
    double busy_ = 0, busyCpu_ = 0;
};

}  // namespace setmpi
