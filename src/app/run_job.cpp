#include "app/run_job.h"
#include "app/rank_loop.h"
#include "app/rank_totals.h"
#include "app/run_distributed.h"
#include "app/scene_exchange.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <type_traits>

#include "common/factory/accel_factory.h"
#include "common/util/byte_pack.h"
#include "common/accel/classical.h"
#include "common/util/errors.h"
#include "common/image/exr_io.h"
#include "common/image/image_error.h"
#include "app/host_output.h"
#include "app/settings.h"
#include "app/verify_eye_rays.h"
#include "common/render/render.h"
#include "common/report/run_report.h"
#include "common/scene/setup.h"

namespace setmpi {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Gib(double bytes) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / double(1ull << 30));
    return buf;
}

// Stops a run that would not fit in memory before anything large is allocated.
void CheckMemory(const Options& options, const Scene& scene, const FrameSpec& frame) {
    const double grid = double(frame.GridWidth()) * double(frame.GridHeight());
    const double frameBytes = grid * (sizeof(int32_t) + 2 * sizeof(float) + sizeof(Vec3)) +
                              double(frame.width) * frame.height * (4 * sizeof(float) + 3);
    const double accelBytes = double(EstimateAcceleratorBytes(scene, options.accel));
    const double mailbox = double(scene.NumPrims()) * sizeof(uint32_t) * options.render.threads;
    const double need = accelBytes + frameBytes + mailbox;
    if (need > double(options.accel.maxMemoryBytes)) {
        throw UsageError("this run needs about " + Gib(need) + " (structure " + Gib(accelBytes) +
                         ", image " + Gib(frameBytes) + "), more than --max-memory " +
                         Gib(double(options.accel.maxMemoryBytes)) +
                         ": lower --res, --octree-height or raise --max-memory");
    }
}

// Rows of the ray grid this rank traces. A stand-in for the PU/AU emulation of issue 5:
// rows dealt round-robin over the ranks, results gathered on the host.
std::vector<int> MyRows(int gridHeight, int rank, int size) {
    std::vector<int> rows;
    for (int j = rank; j < gridHeight; j += size) rows.push_back(j);
    return rows;
}

static_assert(std::is_trivially_copyable_v<RenderStats>);

std::vector<char> PackRows(const std::vector<int>& rows, const FrameBuffers& b,
                           const RenderStats& stats) {
    BytePacker out;
    out.Put(stats);
    const size_t w = size_t(b.gridWidth);
    for (int row : rows) {
        const size_t k = size_t(row) * w;
        out.Put(row);
        out.PutArray(b.ids.data() + k, w);
        out.PutArray(b.t.data() + k, w);
        out.PutArray(b.cosine.data() + k, w);
        out.PutArray(b.color.data() + k, w);
        if (b.HasCost()) out.PutArray(b.cost.data() + k, w);  // --aov cost
    }
    return out.bytes;
}

void UnpackRows(const std::vector<char>& in, FrameBuffers& b, RenderStats& stats) {
    ByteReader r(in);
    stats += r.Get<RenderStats>();
    const size_t w = size_t(b.gridWidth);
    while (!r.AtEnd()) {
        const size_t k = size_t(r.Get<int>()) * w;
        r.GetArray(b.ids.data() + k, w);
        r.GetArray(b.t.data() + k, w);
        r.GetArray(b.cosine.data() + k, w);
        r.GetArray(b.color.data() + k, w);
        if (b.HasCost()) r.GetArray(b.cost.data() + k, w);
    }
}

}  // namespace

int RunJob(MpiSession& mpi, const Options& options) {
    const auto tStart = Clock::now();
    const bool isHost = mpi.Rank() == 0;
    mpi.SetRole(mpi.Size() == 1 ? "host+PU+AU" : (isHost ? "host" : "PU"));
    if (mpi.Size() == 1 && options.dist.intersectTree > 1) {
        throw UsageError("--intersect-tree shares a PU's tests with other PU ranks: run it under "
                         "mpirun (one process tests every list itself)");
    }

    // Ranks share the processors from the start (the scene's broadcast, the set-up).
    if (mpi.Size() > 1) ApplyRankScheduling(options.dist);
    // Under mpirun the host reads the scene and the others take it from its broadcast.
    PreparedScene prepared =
        mpi.Size() > 1 ? ShareScene(options.scene, mpi.Rank()) : PrepareScene(options.scene);
    const Scene& scene = prepared.scene;
    if (isHost && !options.quiet) {
        for (const auto& w : prepared.warnings) {
            std::fprintf(stderr, "set_mpi: warning: %s: %s\n", options.scene.scenePath.c_str(),
                         w.c_str());
        }
    }

    FrameSpec frame;
    frame.width = scene.camera.width;
    frame.height = scene.camera.height;
    frame.corners = options.scene.spd;
    frame.fov = options.fov;
    CheckMemory(options, scene, frame);

    // Read the reference first: a bad one fails before the render, not after.
    std::optional<ExrImage> reference;
    if (!options.referenceExr.empty() && isHost) {
        try {
            reference = ReadExr(options.referenceExr);
        } catch (const RuntimeFailure& e) {
            throw UsageError(std::string("--reference: ") + e.what());  // bad input: exit 2
        }
        CompareRgb(std::vector<Vec3>(size_t(frame.width) * size_t(frame.height)), frame.width,
                   frame.height, *reference, options.referenceExr);  // the size and channels
    }

    RunReport report;
    if (mpi.Size() > 1 && options.accel.kind == AccelKind::kSet && !options.tracePixel) {
        // PARALLEL_SET on the emulated hypercube (issue 5).
        report.accel = AccelName(options.accel.kind);
        report.width = frame.width;
        report.height = frame.height;
        DescribeScene(scene, report);
        report.loadSeconds = prepared.loadSeconds;
        report.argv = options.argv;
        report.settings.referenceExr = options.referenceExr;
        return RunDistributed(mpi, options, prepared, frame, report, Since(tStart), reference);
    }

    const auto tBuild = Clock::now();
    AccelSettings accelSettings = options.accel;
    accelSettings.set.buildThreads = std::max(1, options.render.threads);
    std::unique_ptr<Accelerator> accel = MakeAccelerator(scene, accelSettings, report.structure);
    const double accelSeconds = Since(tBuild);

    if (options.tracePixel) {
        // A diagnostic for one ray: the walk as the structure describes it, and brute force's
        // answer beside it. No image.
        if (!isHost) return 0;
        const auto [px, py] = *options.tracePixel;
        if (px >= frame.GridWidth() || py >= frame.GridHeight()) {
            throw UsageError("--trace-pixel " + std::to_string(px) + "," + std::to_string(py) +
                             " is outside the " + std::to_string(frame.GridWidth()) + "x" +
                             std::to_string(frame.GridHeight()) + " ray grid");
        }
        // The grid's rays as a render makes them.
        const Renderer renderer(scene, *accel, options.render, frame);
        const Ray ray = renderer.GridRay(px, py);
        std::string log;
        TraceContext ctx(scene.NumPrims());
        ctx.walkLog = &log;
        const Hit hit = accel->Intersect(ray, ctx);
        if (log.empty()) {
            log = std::string("(") + AccelName(options.accel.kind) +
                  " does not describe its walk)\n";
        }
        TraceContext refCtx(scene.NumPrims());
        const Hit ref = Classical(scene).Intersect(ray, refCtx);
        std::printf("pixel (%d, %d), %s:\n%s", px, py, AccelName(options.accel.kind), log.c_str());
        std::printf("counts: %llu tests, %llu avoided by the mailbox, %llu steps\n",
                    (unsigned long long)ctx.counters.attempted,
                    (unsigned long long)ctx.counters.avoided,
                    (unsigned long long)ctx.counters.steps);
        std::printf("brute force: %s\n",
                    ref.primId == hit.primId && ref.t == hit.t ? "the same hit" : "DIFFERS");
        if (accel->TracesPackets()) {
            // In a render the ray walks with its 4 x 4 tile (Renderer::TraceBand).
            const int side = Renderer::kTileSide;
            const int x0 = px - px % side, y0 = py - py % side;
            const int x1 = std::min(x0 + side, frame.GridWidth()) - 1;
            const int y1 = std::min(y0 + side, frame.GridHeight()) - 1;
            std::vector<Ray> tile;
            size_t mine = 0;
            for (int j = y0; j <= y1; ++j) {
                for (int i = x0; i <= x1; ++i) {
                    if (i == px && j == py) mine = tile.size();
                    tile.push_back(renderer.GridRay(i, j));
                }
            }
            std::vector<Hit> hits(tile.size());
            TraceContext packetCtx(scene.NumPrims());
            accel->IntersectMany(tile.data(), tile.size(), packetCtx, hits.data());
            std::printf("in a render it walks in the packet of pixels (%d, %d) to (%d, %d): %llu "
                        "steps for its %zu rays, %llu tests; its hit there: %s\n",
                        x0, y0, x1, y1, (unsigned long long)packetCtx.counters.steps, tile.size(),
                        (unsigned long long)packetCtx.counters.attempted,
                        hits[mine].primId == hit.primId && hits[mine].t == hit.t ? "the same"
                                                                                  : "DIFFERS");
        }
        return 0;
    }

    FrameBuffers buffers;
    buffers.Resize(frame.GridWidth(), frame.GridHeight(), options.render.aovCost);
    const std::vector<int> rows = MyRows(frame.GridHeight(), mpi.Rank(), mpi.Size());
    // On by default on a terminal, and under mpirun, which hides the terminal from the ranks
    // (it forwards their stderr to the user's): -q or --no-progress turn it off.
    const bool showProgress =
        isHost && !options.quiet &&
        options.progress.value_or(isatty(STDERR_FILENO) != 0 || LaunchedByMpi());
    RenderStats stats;
    const auto tTrace = Clock::now();
    {
        Renderer renderer(scene, *accel, options.render, frame);
        ProgressBar progress(rows.size(), showProgress, "tracing");
        const bool complete = renderer.RenderRows(rows, buffers, stats, &progress);
        progress.Finish();
        if (!complete) throw Interruption("interrupted: no output written");
    }
    const double traceSecondsLocal = Since(tTrace);

    if (mpi.Size() > 1) {
        std::vector<std::vector<char>> parts = GatherBytes(PackRows(rows, buffers, stats), 0);
        if (isHost) {
            stats = RenderStats{};
            for (const auto& part : parts) UnpackRows(part, buffers, stats);
        }
    }
    const double traceSeconds = Since(tTrace);
    if (!isHost) return 0;

    report.accel = AccelName(options.accel.kind);
    report.ranks = mpi.Size();
    report.width = frame.width;
    report.height = frame.height;
    DescribeScene(scene, report);
    report.stats = stats;
    report.accelBytes = accel->Bytes();
    report.loadSeconds = prepared.loadSeconds;
    report.preprocessSeconds = prepared.buildSeconds + accelSeconds;
    report.traceSeconds = traceSeconds;
    report.argv = options.argv;
    report.settings.referenceExr = options.referenceExr;
    RankTotals me;
    me.render = stats;
    me.busy = traceSecondsLocal;
    report.perRank.push_back(DescribeRank(me, mpi.Role(), false));
    if (reference) {
        report.error = CompareRgb(ResolvePixels(frame, buffers.color), frame.width, frame.height,
                                  *reference, options.referenceExr);
    }
    if (options.verifyEvery) {
        report.verify = CheckedAgainstBruteForce(scene, frame, buffers, options);
    }
    report.totalSeconds = Since(tStart);
    WriteRunOutputs(options, frame, buffers, report);
    if (!options.quiet) std::fputs(SummaryText(report).c_str(), stderr);
    return 0;
}

}  // namespace setmpi
