// The settings of the distributed run (issue 5, dissertation 8.3) that the router, the rank
// layout, the slice storage and the roles take: the command line's (app/options.h) share for
// this layer, so the layer needs no more of it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/render/render_settings.h"

namespace setmpi {

// Which AU holds which slice (dist/slice_storage.h).
enum class StorageScheme { kConsecutive, kInterleaved };

// The distributed run (issue 5, dissertation 8.3): how the ranks of `mpirun -np N` share the
// work. Ignored by a single process, which is host, PU and AU at once.
enum class Roles { kSplit, kMerged };
enum class Schedule { kOnDemand, kRoundRobin };
enum class Controller { kReplicated, kHost, kRank };
enum class Topology { kHypercube, kFull };
enum class FaultKind { kNone, kKill, kHang };
// How a PU gets the structure it walks: it keeps SET's bricks, sent whole at the set-up, and
// traces bands of the image as the single process does (cached); or it asks the AUs for the
// object lists of every ray window it walks (requests: the dissertation's PARALLEL_SET,
// nothing kept unless --cache-cells).
enum class Scheme { kCached, kRequests };

struct DistributedOptions {
    Scheme scheme = Scheme::kCached;
    Roles roles = Roles::kSplit;
    int aus = 0;  // --au: AUs in split mode; 0: one per 8 ranks (at least 1)
    StorageScheme storage = StorageScheme::kConsecutive;
    int k = 1;
    Schedule schedule = Schedule::kOnDemand;
    Controller controller = Controller::kReplicated;
    Topology topology = Topology::kHypercube;
    // Most object-list requests (and answers) in one message. A PU sends a batch as soon as it
    // is full, so the AU starts on it while the PU runs its other trees: 4096 made a PU send
    // once a round and wait (np 4 1.3x slower; docs/bench-mpi-batch.md).
    int batch = 512;
    // Start rays a PU traces at once: 4096 since the PUs prefetch their next trees, which
    // halves the CPU spent waiting at the wall time of 2048 (docs/bench-mpi-inflight.md).
    int inFlight = 4096;
    int cacheCells = 0;    // PU cache of received object lists (0: the pure request scheme)
    // --intersect-tree P[,L] (dissertation 8.6): a PU hands a window's candidate list longer
    // than L to the subcube of up to P = 2^j PU ranks around it, which test it in shares and
    // reduce the nearest hit along the subcube's links (1: every PU tests its own lists).
    int intersectTree = 1;
    int intersectTreeMin = 16;
    // --node-memory: what PARALLEL_SET may keep on one rank (0: no limit), and the preset's
    // name if one was given (ipsc1, ipsc2, ipsc860).
    uint64_t nodeMemoryBytes = 0;
    std::string nodeMemoryName;
    // The PU box cache's budget in bytes (0: none), set by the run from --node-memory when the
    // bricks do not fit a PU whole.
    uint64_t cacheBytes = 0;
    int hotSlices = 0;     // --hot-slices N: AUs count candidates per slice; report the N hottest
    float firstWindow = 0.5f;
    double timeoutSeconds = 120.0;  // watchdog: no message for this long while waiting
    // A waiting rank's sleeps: 50-500 us since the PUs got faster (prefetching) and waited
    // more, up to 11% of the CPU at 30-300 (docs/bench-mpi-backoff.md).
    int backoffMinUs = 50, backoffMaxUs = 500;
    // --sched-policy: every rank runs as SCHED_BATCH (true) or the normal policy. Batch ranks do
    // not preempt one another on waking, so on an oversubscribed machine an idle rank's poll
    // does not cut a tracing rank's turn short (scripts/bench/bench-sched).
    bool schedBatch = true;
    FaultKind fault = FaultKind::kNone;
    int faultRank = -1;
    uint64_t faultAfterSends = 0;
    std::string model;  // --model: ipsc1, ipsc2, ipsc860 or here (empty: none)
    std::vector<double> modelCosts;  // --model-costs for here: test, step, shade, serve, message, byte, hop (s)
};

// What the roles (host, PU) take: how to trace, and how to share the work.
struct RoleSettings {
    RenderSettings render;
    DistributedOptions dist;
};

}  // namespace setmpi
