#include "app/run_distributed.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "app/phase_watchdog.h"
#include "app/rank_loop.h"
#include "app/rank_totals.h"
#include "app/set_exchange.h"
#include "comm/mpi_transport.h"
#include "common/util/errors.h"
#include "app/host_output.h"
#include "app/verify_eye_rays.h"
#include "dist/node_memory.h"
#include "app/rank_roles.h"
#include "common/image/image_error.h"
#include "common/util/progress.h"

namespace setmpi {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

int RunDistributed(MpiSession& mpi, const Options& options, const PreparedScene& prepared,
                   const FrameSpec& frame, RunReport& report, double sinceStart,
                   const std::optional<ExrImage>& reference) {
    const auto t0 = Clock::now();
    const int rank = mpi.Rank(), size = mpi.Size();
    const RankLayout layout = RankLayout::Make(size, options.dist);
    mpi.SetRole(layout.RoleName(rank));
    const bool isHost = rank == 0;
    const Scene& scene = prepared.scene;
    if (isHost && !options.quiet) {
        std::fprintf(stderr, "set_mpi: %d ranks, %s roles, %s scheme: %s\n", size,
                     Name(options.dist.roles), Name(options.dist.scheme), layout.Describe().c_str());
    }

    PhaseWatchdog watchdog(mpi, options.dist.timeoutSeconds);
    watchdog.Enter("the set-up (sending the structure out)");
    // What this run does: the command line's options, after --node-memory's choice below.
    Options run = options;
    bool cached = options.dist.scheme == Scheme::kCached;
    // Set-up (8.3.1). Cached: two ranks build SET's bricks and every PU gets them whole.
    // Requests: the host builds SET and sends every rank its part.
    CachedSetup cachedSetup;
    SetDistribution parts;
    if (cached) {
        cachedSetup = ShareBricks(scene, options, layout, rank);
        const uint64_t limit = options.dist.nodeMemoryBytes;
        if (limit > 0 && cachedSetup.structureBytes > limit) {
            // The bricks do not fit a PU whole: the PUs keep the boxes they use, as many as
            // the node memory holds, and the AUs serve the others (moving data to rays on
            // demand instead of all at once).
            if (isHost && !options.quiet) {
                std::fprintf(stderr,
                             "set_mpi: --node-memory %s: SET's bricks (%s) do not fit a PU; "
                             "the PUs keep the boxes they use and ask the AUs for the others\n",
                             ByteSizeText(limit).c_str(),
                             ByteSizeText(cachedSetup.structureBytes).c_str());
            }
            cachedSetup.Release();
            cachedSetup = CachedSetup{};
            cached = false;
            run.dist.scheme = Scheme::kRequests;
            run.dist.cacheBytes = NodeCacheBudget(options.dist);
        }
    }
    if (cached) {
        const size_t none[3] = {0, 0, 0};
        parts.storage = SliceStorage(options.dist.storage, options.dist.k,
                                     int(layout.aus.size()), none);
        parts.facts = cachedSetup.facts;
        parts.structureBytes = cachedSetup.structureBytes;
    } else {
        // The request scheme's own cache (--cache-cells) is bounded by the node memory too.
        if (run.dist.nodeMemoryBytes > 0 && run.dist.cacheCells > 0) {
            run.dist.cacheBytes = NodeCacheBudget(run.dist);
        }
        parts = ShareStructure(scene, run, layout, rank);
    }
    const double setupSeconds = Seconds(Clock::now() - t0);
    watchdog.Leave();

    FrameBuffers hostBuffers;
    if (isHost) hostBuffers.Resize(frame.GridWidth(), frame.GridHeight(), options.render.aovCost);
    // On by default: mpirun hides the terminal from the ranks (it forwards their stderr).
    const bool showProgress = isHost && !options.quiet && options.progress.value_or(true);
    ProgressBar progress(uint64_t(frame.GridWidth()) * uint64_t(frame.GridHeight()),
                         showProgress, "tracing");

    MpiTransport transport;
    Router router(transport, options.dist.topology);
    RankLoop loop(router, options.dist, rank);
    const size_t slicesHeld = [&] {
        if (layout.auIndex[size_t(rank)] < 0) return size_t(0);
        return parts.storage.SlicesPerAu()[size_t(layout.auIndex[size_t(rank)])];
    }();
    RankRoles roles =
        cached ? MakeCachedRoles(router, layout, run, scene, frame, cachedSetup.tracer.get(),
                                 isHost ? &hostBuffers : nullptr, &progress)
               : MakeRankRoles(router, layout, run, scene, frame, parts,
                               isHost ? &hostBuffers : nullptr, &progress);
    // --node-memory: every AU's share must fit its node (all ranks stop together if not).
    if (!cached && run.dist.nodeMemoryBytes > 0) {
        CheckAuShares(layout, run.dist, roles.store ? roles.store->Bytes() : 0, rank);
    }
    Node& node = *roles.node;
    watchdog.Enter("the set-up (the AUs' box layouts)");
    // A PU with a cache walks the AUs' boxes itself: every AU's layout to every rank.
    if (!cached && (run.dist.cacheCells > 0 || run.dist.cacheBytes > 0)) {
        ShareUnitLayouts(layout, roles);
    }
    watchdog.Leave();

    // The trace: every rank steps its roles until the host's stop arrives.
    const auto tTrace = Clock::now();
    const double cpu0 = CpuSeconds(), threadCpu0 = ThreadCpuSeconds();
    loop.Run(node);
    // The end: finish the sends still going, then a barrier that keeps forwarding the last
    // messages of others (the stop passes through the cube too).
    std::vector<char> drop;
    watchdog.Enter("the end of the run (last sends, barrier, reduction)");
    while (transport.SendsPending()) {
        while (router.Receive(drop)) {}
        std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
    BarrierPolling([&] { while (router.Receive(drop)) {} });
    const double wall = Seconds(Clock::now() - tTrace);
    cachedSetup.Release();  // the bricks' shared memory: nothing traces any more
    progress.Finish();

    RankTotals mine;
    mine.rank = rank;
    mine.roles = layout.roles[size_t(rank)];
    mine.busy = loop.BusySeconds();
    mine.idle = std::max(0.0, wall - loop.BusySeconds());
    mine.cpu = CpuSeconds() - cpu0;
    // Waiting: the loop thread's CPU time outside the steps that did something (polling and
    // sleeping). The process's other threads (MPI's and PMIx's) are in cpu, not here.
    mine.idleCpu = std::max(0.0, ThreadCpuSeconds() - threadCpu0 - loop.BusyCpuSeconds());
    mine.router = router.Stats();
    if (roles.pu) {
        mine.render = roles.pu->Stats();
        mine.pu = roles.pu->Counters();
    }
    if (roles.cachedPu) {
        mine.render = roles.cachedPu->Stats();
        mine.pu = roles.cachedPu->Counters();
        mine.pu.keptBytes = cachedSetup.structureBytes;
    }
    if (roles.au) {
        mine.au = roles.au->Counters();
        mine.auFaces = roles.store->NumFaces();
        mine.auBytes = roles.store->Bytes();
        mine.auSlices = slicesHeld;
        mine.slices = roles.store->Slices().Counts();
    }
    const std::vector<std::vector<char>> gathered = GatherBytes(PackTotals(mine), 0);
    watchdog.Leave();
    if (!isHost) {
        BarrierSleeping();  // while the host writes the outputs
        return 0;
    }

    std::vector<RankTotals> all;
    for (const auto& g : gathered) all.push_back(UnpackTotals(g));
    SummariseRun(all, layout, run, parts.storage, roles.host->RaysReported(), report);
    ModelRun(all, layout, run, report.mpi);
    report.ranks = size;
    report.structure = parts.facts;
    report.accelBytes = parts.structureBytes;
    if (!cached) {
        // The request scheme's structure is spread: what every rank holds (positions,
        // extents) and each AU's share of the faces.
        for (const RankTotals& t : all) report.accelBytes += t.auBytes;
    }
    report.preprocessSeconds = prepared.buildSeconds + setupSeconds;
    report.traceSeconds = wall;
    if (reference) {
        report.error = CompareRgb(ResolvePixels(frame, hostBuffers.color), frame.width, frame.height,
                                  *reference, options.referenceExr);
    }
    if (options.verifyEvery) {
        report.verify = CheckedAgainstBruteForce(scene, frame, hostBuffers, options);
    }
    report.totalSeconds = sinceStart + Seconds(Clock::now() - t0);
    WriteRunOutputs(options, frame, hostBuffers, report);
    if (!options.quiet) std::fputs(SummaryText(report).c_str(), stderr);
    BarrierSleeping();
    return 0;
}

}  // namespace setmpi
