#include "app/run_distributed.h"

#include <sys/prctl.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "app/phase_watchdog.h"
#include "app/rank_totals.h"
#include "common/util/byte_pack.h"
#include "comm/mpi_transport.h"
#include "common/util/errors.h"
#include "host/host_output.h"
#include "host/set_distribution.h"
#include "common/image/image_error.h"
#include "common/util/interrupt.h"
#include "common/util/progress.h"
#include "pu/cell_cache.h"

namespace setmpi {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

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

// The host's structure, cut: the part every rank gets, and each AU's faces.
std::vector<char> PackCommon(const SetDistribution& d) {
    BytePacker p;
    p.Put(d.box);
    p.Put(d.scale);
    for (int a = 0; a < 3; ++a) p.PutVector(d.positions[a]);
    p.PutVector(d.pieces);
    p.PutVector(d.extents);
    p.PutVector(d.unitBoxes);
    p.Put(d.facts.slices);
    p.Put(d.facts.duplicatesRemoved);
    p.Put(d.facts.cells);
    p.Put(d.facts.emptyCells);
    p.Put(uint64_t(d.structureBytes));
    p.Put(d.buildSeconds);
    return p.bytes;
}

void UnpackCommon(const std::vector<char>& bytes, const Options& o, int nAus, SetDistribution& d) {
    ByteReader r(bytes);
    d.box = r.Get<Aabb>();
    d.scale = r.Get<float>();
    for (int a = 0; a < 3; ++a) d.positions[a] = r.GetVector<float>();
    d.pieces = r.GetVector<ExtentPiece>();
    d.extents = r.GetVector<Aabb>();
    d.unitBoxes = r.GetVector<Aabb>();
    r.GetArray(d.facts.slices, 3);
    d.facts.duplicatesRemoved = r.Get<uint64_t>();
    d.facts.cells = r.Get<uint64_t>();
    d.facts.emptyCells = r.Get<uint64_t>();
    d.structureBytes = size_t(r.Get<uint64_t>());
    d.buildSeconds = r.Get<double>();
    const size_t counts[3] = {d.positions[0].size(), d.positions[1].size(), d.positions[2].size()};
    d.storage = SliceStorage(o.dist.storage, o.dist.k, nAus, counts);
    d.facesPerAu.assign(size_t(nAus), {});
}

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
    const int nAus = int(layout.aus.size());
    if (isHost && !options.quiet) {
        std::fprintf(stderr, "set_mpi: %d ranks, %s roles: %s\n", size, Name(options.dist.roles),
                     layout.Describe().c_str());
    }

    PhaseWatchdog watchdog(mpi, options.dist.timeoutSeconds);
    watchdog.Enter("the set-up (sending the structure out)");
    // Set-up (8.3.1): the host builds SET and sends every rank the slice positions and the
    // extents, and each AU the faces of its slices.
    SetDistribution parts;
    std::vector<char> common;
    std::vector<std::vector<char>> faceParts;
    if (isHost) {
        parts = DistributeSet(scene, options, nAus);
        common = PackCommon(parts);
        faceParts.resize(size_t(size));
        for (int unit = 0; unit < nAus; ++unit) {
            BytePacker p;
            p.PutVector(parts.facesPerAu[size_t(unit)]);
            faceParts[size_t(layout.aus[size_t(unit)])] = std::move(p.bytes);
        }
    }
    BroadcastBytes(common, 0);
    std::vector<char> myFaces = ScatterBytes(faceParts, 0);
    faceParts.clear();
    if (!isHost) UnpackCommon(common, options, nAus, parts);
    common.clear();
    if (layout.auIndex[size_t(rank)] >= 0) {
        ByteReader r(myFaces);
        parts.facesPerAu[size_t(layout.auIndex[size_t(rank)])] = r.GetVector<BrickFace>();
    }
    if (isHost) {
        // The host keeps only what its own roles need.
        for (int unit = 0; unit < nAus; ++unit) {
            if (layout.aus[size_t(unit)] != rank) parts.facesPerAu[size_t(unit)] = {};
        }
    }
    const double setupSeconds = Seconds(Clock::now() - t0);
    watchdog.Leave();

    FrameBuffers hostBuffers;
    if (isHost) hostBuffers.Resize(frame.GridWidth(), frame.GridHeight());
    // On by default: mpirun hides the terminal from the ranks (it forwards their stderr).
    const bool showProgress = isHost && !options.quiet && options.progress.value_or(true);
    ProgressBar progress(uint64_t(frame.GridWidth()) * uint64_t(frame.GridHeight()),
                         showProgress, "tracing");

    MpiTransport transport;
    Router router(transport, options.dist.topology);
    bool hung = false;
    if (options.dist.fault != FaultKind::kNone && options.dist.faultRank == rank) {
        router.afterSend = [&](uint64_t sends) {
            if (sends != options.dist.faultAfterSends) return;
            if (options.dist.fault == FaultKind::kKill) raise(SIGKILL);
            hung = true;
        };
    }
    const size_t slicesHeld = [&] {
        if (layout.auIndex[size_t(rank)] < 0) return size_t(0);
        return parts.storage.SlicesPerAu()[size_t(layout.auIndex[size_t(rank)])];
    }();
    RankRoles roles = MakeRankRoles(router, layout, options, scene, frame, parts,
                                    isHost ? &hostBuffers : nullptr, &progress);
    Node& node = *roles.node;
    watchdog.Enter("the set-up (the AUs' box layouts)");
    if (options.dist.cacheCells > 0) {
        // A PU with a cache walks the AUs' boxes itself: every AU's layout to every rank.
        std::vector<char> mine;
        if (roles.store) mine = PackLayout(LayoutOf(*roles.store));
        const std::vector<std::vector<char>> all = GatherBytes(mine, 0);
        BytePacker p;
        if (isHost) {
            for (int unit = 0; unit < nAus; ++unit) p.PutVector(all[size_t(layout.aus[size_t(unit)])]);
        }
        BroadcastBytes(p.bytes, 0);
        ByteReader r(p.bytes);
        std::vector<UnitLayout> layouts;
        for (int unit = 0; unit < nAus; ++unit) layouts.push_back(UnpackLayout(r.GetVector<char>()));
        if (roles.pu) roles.pu->SetUnitLayouts(std::move(layouts));
    }
    watchdog.Leave();

    // The loop: work while there is work; otherwise sleep, a little longer each time, so a
    // waiting rank leaves the processor to the working ones (Open MPI's blocking waits poll).
    prctl(PR_SET_TIMERSLACK, 1000UL);  // 1 us: short sleeps stay short
    const auto tTrace = Clock::now();
    const double cpu0 = CpuSeconds(), threadCpu0 = ThreadCpuSeconds();
    double busy = 0;
    // CPU time spent working: the thread's CPU clock around every step that did something;
    // the rest of the rank's CPU time went to waiting (polling and sleeping).
    double busyCpu = 0;
    auto lastActivity = Clock::now();
    // --backoff: the default 50 to 500 us (DistributedOptions) took the least CPU at about the
    // wall time of shorter sleeps once the PUs prefetched (docs/bench-mpi-backoff.md); the first
    // sleeps after a step of work are where a waiting rank spends its CPU, longer ones cost
    // wall time.
    const std::chrono::microseconds kMinBackoff(options.dist.backoffMinUs),
        kMaxBackoff(options.dist.backoffMaxUs);
    std::chrono::microseconds backoff = kMinBackoff;
    while (!node.Stopped()) {
        if (hung) {
            // --fault hang: stop answering, and wait to be torn down.
            for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
        }
        if (Interrupted()) throw Interruption("interrupted: no output written");
        const auto s0 = Clock::now();
        const double c0 = ThreadCpuSeconds();
        if (node.Step()) {
            busyCpu += ThreadCpuSeconds() - c0;
            const auto s1 = Clock::now();
            busy += Seconds(s1 - s0);
            lastActivity = s1;
            backoff = kMinBackoff;
            continue;
        }
        const auto now = Clock::now();
        if (Seconds(now - lastActivity) > options.dist.timeoutSeconds) {
            const std::string what = node.WaitingFor();
            if (!what.empty()) {
                char secs[32];
                std::snprintf(secs, sizeof secs, "%g", options.dist.timeoutSeconds);
                throw RuntimeFailure(std::string("watchdog: no message for ") + secs +
                                     " s (--timeout) while waiting for " + what);
            }
        }
        std::this_thread::sleep_for(backoff);
        backoff = std::min(2 * backoff, kMaxBackoff);
    }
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
    progress.Finish();

    RankTotals mine;
    mine.rank = rank;
    mine.roles = layout.roles[size_t(rank)];
    mine.busy = busy;
    mine.idle = std::max(0.0, wall - busy);
    mine.cpu = CpuSeconds() - cpu0;
    // Waiting: the loop thread's CPU time outside the steps that did something (polling and
    // sleeping). The process's other threads (MPI's and PMIx's) are in cpu, not here.
    mine.idleCpu = std::max(0.0, ThreadCpuSeconds() - threadCpu0 - busyCpu);
    mine.router = router.Stats();
    if (roles.pu) {
        mine.render = roles.pu->Stats();
        mine.pu = roles.pu->Counters();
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
    if (!isHost) return 0;

    std::vector<RankTotals> all;
    for (const auto& g : gathered) all.push_back(UnpackTotals(g));
    SummariseRun(all, layout, options, parts.storage, roles.host->RaysReported(), report);
    ModelRun(all, layout, options, report.mpi);
    report.ranks = size;
    report.structure = parts.facts;
    report.accelBytes = parts.structureBytes;
    report.preprocessSeconds = prepared.buildSeconds + setupSeconds;
    report.traceSeconds = wall;
    if (reference) {
        report.error = CompareRgb(ResolvePixels(frame, hostBuffers.color), frame.width, frame.height,
                                  *reference, options.referenceExr);
    }
    report.totalSeconds = sinceStart + Seconds(Clock::now() - t0);
    WriteRunOutputs(options, frame, hostBuffers, report);
    if (!options.quiet) std::fputs(SummaryText(report).c_str(), stderr);
    return 0;
}

}  // namespace setmpi
