// What a run reports: the statistics JSON of interface.md and the summary table on stderr.
// Built from counters only, so every rank layout that traces the same rays reports the same.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <optional>

#include "common/factory/accel_factory.h"
#include "common/image/image_error.h"
#include "common/render/render.h"
#include "common/geometry/scene.h"
#include "common/util/stats.h"

namespace setmpi {

// One rank's statistics, as the per_rank entries of the JSON list them (the registry of what a
// rank counted is in app/rank_totals.cpp; the summary reads them by name).
struct RankReport {
    int rank = 0;
    std::string role;
    StatList stats;  // "rays", "requests_served", "messages_sent", ..., "busy_s", ...
};

struct LinkReport {
    int a = 0, b = 0;
    uint64_t messages = 0, bytes = 0;  // both directions
};

struct MpiReport {
    bool distributed = false;
    std::string layout;  // "0 host, 1 AU, ..."
    std::string scheme;  // cached or requests (--scheme)
    std::string topology, roles, schedule, controller, storage;
    uint64_t messages = 0, bytes = 0;  // end-to-end
    uint64_t hops = 0;                 // links crossed, over all end-to-end messages
    std::vector<uint64_t> hopHistogram;
    std::vector<LinkReport> links;
    int aus = 0, ausUsed = 0;
    int cacheCells = 0;
    // --node-memory: the limit (0: none), its preset's name, and the PU cache's budget when
    // the bricks did not fit a PU whole (0: they did).
    uint64_t nodeMemoryBytes = 0, cacheBytes = 0;
    std::string nodeMemoryName;
    // --hot-slices: the slices whose faces the AUs reported most, hottest first, and the
    // candidates over all slices.
    struct HotSlice {
        uint64_t slice = 0;
        int axis = 0;
        uint32_t index = 0;
        float position = 0;
        int au = 0;
        uint64_t candidates = 0;
    };
    int hotSlicesAsked = 0;
    std::vector<HotSlice> hotSlices;
    uint64_t sliceCandidates = 0;
    uint64_t slicesWithCandidates = 0;
    double imbalancePu = 0, imbalanceAu = 0;  // max / mean: rays traced, requests served
    double imbalancePuBusy = 0, imbalanceAuBusy = 0;
    std::string model;  // --model: the machine
    std::vector<double> modelSeconds;  // predicted, per dimension d = 1..7 (index d - 1)
    double modelHereSeconds = 0;       // this run predicted on that machine
};

// What the report needs of the command line (filled by the program, src/app).
struct ReportSettings {
    std::string referenceExr;  // --reference: the error section names it
};

// --verify-every N: every Nth eye ray of the grid traced again by brute force.
struct EyeRayCheck {
    uint64_t every = 0, rays = 0, differ = 0;
    int firstX = -1, firstY = -1;  // the first grid point that differs, row by row
};

struct RunReport {
    std::string scene;
    std::string accel;
    int ranks = 1;
    int width = 0, height = 0;
    uint64_t spheres = 0, triangles = 0, polygons = 0, cones = 0, degenerate = 0;
    RenderStats stats;
    uint64_t nPrimitiveIds = 0;
    size_t accelBytes = 0;
    double loadSeconds = 0.0, preprocessSeconds = 0.0, traceSeconds = 0.0, totalSeconds = 0.0;
    // Writing the image files (EXR, PNG previews, hit map) before the statistics.
    double outputSeconds = 0.0;
    std::vector<RankReport> perRank;
    MpiReport mpi;
    StructureFacts structure;
    std::vector<std::string> argv;
    ReportSettings settings;
    std::optional<ImageError> error;  // against --reference
    std::optional<EyeRayCheck> verify;  // --verify-every
};

// Fills the scene-derived fields (path, primitive counts).
void DescribeScene(const Scene& scene, RunReport& report);

// The statistics of one accelerator walk kind (the per_kind objects), in their JSON order.
StatList KindStats(const TraceCounters& c);

std::string StatsJson(const RunReport& report);
std::string SummaryText(const RunReport& report);

}  // namespace setmpi
