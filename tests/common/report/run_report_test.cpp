// The run report (src/common/report/run_report.cpp): the --stats JSON lists every key of
// interface.md in its order, its values come from the counters through the registries, and
// the summary's lines read the same counters.
#include "common/report/run_report.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace setmpi {
namespace {

// Each key, as `"key": `, found in `text` after the one before it.
void ExpectKeysInOrder(const std::string& text, const std::vector<std::string>& keys) {
    size_t at = 0;
    for (const std::string& k : keys) {
        const size_t found = text.find("\"" + k + "\": ", at);
        ASSERT_NE(found, std::string::npos) << "key " << k << " missing or out of order in\n"
                                            << text;
        at = found + 1;
    }
}

RunReport SingleRun() {
    RunReport r;
    r.scene = "balls.nff";
    r.accel = "set";
    r.width = 4;
    r.height = 2;
    r.nPrimitiveIds = 10;
    r.stats.eye.rays = 8;
    r.stats.eye.attempted = 20;
    r.stats.eye.steps = 12;
    r.stats.eye.testHits = 5;
    r.stats.primaryHit = 6;
    r.stats.shadow.rays = 4;
    r.stats.shadow.attempted = 4;
    r.stats.shadowBlocked = 1;
    r.stats.secondary.rays = 3;
    r.stats.secondaryHit = 2;
    r.stats.cutoffSaved = 7;
    RankReport me;
    me.role = "host";
    me.stats.Add("rays", uint64_t{15});
    me.stats.Add("requests_served", uint64_t{0});
    me.stats.Add("messages_sent", uint64_t{0});
    me.stats.Add("bytes_sent", uint64_t{0});
    me.stats.Add("busy_s", 0.5);
    r.perRank.push_back(me);
    return r;
}

TEST(RunReport, JsonHasEveryKeyInOrder) {
    const std::string json = StatsJson(SingleRun());
    ExpectKeysInOrder(json, {
        "schema", "version", "command_line", "date", "scene", "accel", "ranks", "width",
        "height", "primitives", "spheres", "triangles", "polygons", "cones",
        "degenerate_left_out", "rays", "primary", "primary_hit", "shadow", "shadow_blocked",
        "secondary", "secondary_hit", "reflected", "refracted", "total", "saved",
        "shadow_rays_light_behind", "rays_below_cutoff", "eye_rays_adaptive_sampling",
        "intersections", "attempted", "avoided", "total", "skipped_by_marks", "per_kind",
        "eye", "rays", "attempted", "avoided", "test_hits", "skipped_by_marks", "steps",
        "steps_per_ray", "blank_jumps", "skipped_slices", "rejected_by_face",
        "objects_per_ray", "shadow", "rays", "secondary", "rays", "objects_per_ray",
        "hit_ratio_pct", "filter_ratio", "empty_cells_pct", "slices", "x", "y", "z",
        "duplicates_removed", "cells", "bytes", "structure", "time", "load_s",
        "preprocess_s", "trace_s", "total_s", "output_s", "mpi", "messages", "bytes", "hops",
        "per_rank", "rank", "role", "rays", "requests_served", "messages_sent", "bytes_sent",
        "busy_s", "links"});
    // Not a distributed run: no distributed keys.
    EXPECT_EQ(json.find("\"layout\""), std::string::npos);
    EXPECT_EQ(json.find("\"error\""), std::string::npos);
}

TEST(RunReport, JsonValuesComeFromTheCounters) {
    const std::string json = StatsJson(SingleRun());
    ExpectKeysInOrder(json, {"rays"});
    EXPECT_NE(json.find("\"primary\": 8,"), std::string::npos) << json;
    EXPECT_NE(json.find("\"primary_hit\": 6,"), std::string::npos);
    EXPECT_NE(json.find("\"shadow_blocked\": 1,"), std::string::npos);
    EXPECT_NE(json.find("\"secondary_hit\": 2,"), std::string::npos);
    EXPECT_NE(json.find("\"total\": 15\n"), std::string::npos);  // the rays of all kinds
    EXPECT_NE(json.find("\"rays_below_cutoff\": 7,"), std::string::npos);
    EXPECT_NE(json.find("\"steps_per_ray\": 1.5,"), std::string::npos);  // 12 steps / 8 rays
    EXPECT_NE(json.find("\"objects_per_ray\": 2.5\n"), std::string::npos);  // eye: 20 / 8
    EXPECT_NE(json.find("\"busy_s\": 0.5\n"), std::string::npos);
}

TEST(RunReport, ErrorSectionNamesTheReference) {
    RunReport r = SingleRun();
    r.settings.referenceExr = "ref.exr";
    r.error = ImageError{};
    r.error->psnrDb = 40.0;
    const std::string json = StatsJson(r);
    ExpectKeysInOrder(json, {"rays", "total", "error", "reference", "rmse", "max_abs",
                             "psnr_db", "saved"});
    EXPECT_NE(json.find("\"reference\": \"ref.exr\""), std::string::npos);
    EXPECT_NE(SummaryText(r).find("  error against ref.exr: RMSE 0.00000, max 0.0000, PSNR "
                                  "40.00 dB\n"),
              std::string::npos);
}

TEST(RunReport, SummaryLinesReadTheCounters) {
    const std::string text = SummaryText(SingleRun());
    EXPECT_EQ(text.substr(0, text.find("  time:")),
              "balls.nff: set, 1 rank(s), 4x2, 10 primitives\n"
              "  rays: 8 primary (6 hit), 4 shadow (1 blocked), 3 secondary\n"
              "  tests: 24 attempted, 0 avoided, 1.60 objects/ray, 0.80 steps/ray\n");
}

// A distributed run's ranks: every statistic of a rank's list is written in its order (with
// "queues/..." nested), summed where the mpi section and the summary total them.
TEST(RunReport, DistributedRanksFromTheirStatLists) {
    RunReport r = SingleRun();
    r.perRank.clear();
    r.mpi.distributed = true;
    r.mpi.topology = "full";
    r.mpi.roles = "split";
    r.mpi.storage = "consecutive";
    r.mpi.cacheCells = 4;
    for (int rank = 0; rank < 2; ++rank) {
        RankReport rr;
        rr.rank = rank;
        rr.role = rank == 0 ? "host" : "PU";
        rr.stats.Add("rays", uint64_t(10 * rank));
        rr.stats.Add("requests_served", uint64_t{0});
        rr.stats.Add("messages_sent", uint64_t(3 + rank));
        rr.stats.Add("bytes_sent", uint64_t{100});
        rr.stats.Add("busy_s", 0.25);
        rr.stats.Add("idle_s", 0.125);
        rr.stats.Add("cpu_s", 1.0);
        rr.stats.Add("idle_cpu_s", 0.5);
        rr.stats.Add("requests_sent", uint64_t(7 * rank));
        rr.stats.Add("queues/input_max", uint64_t{2});
        rr.stats.Add("queues/input_mean", 1.5);
        rr.stats.Add("cache_hits", uint64_t(3 * rank));
        rr.stats.Add("cache_misses", uint64_t{1});
        r.perRank.push_back(rr);
    }
    const std::string json = StatsJson(r);
    ExpectKeysInOrder(json, {"mpi", "layout", "topology", "cpu_s", "idle_cpu_s",
                             "idle_cpu_share", "cache", "cells", "hits", "misses", "hit_ratio",
                             "per_rank", "rank", "role", "rays", "busy_s", "idle_s", "cpu_s",
                             "idle_cpu_s", "requests_sent", "queues", "input_max", "input_mean",
                             "cache_hits", "cache_misses", "rank", "links"});
    EXPECT_NE(json.find("\"cpu_s\": 2.0,"), std::string::npos) << json;  // summed over ranks
    EXPECT_NE(json.find("\"hits\": 3,"), std::string::npos);
    EXPECT_NE(json.find("\"hit_ratio\": 0.6,"), std::string::npos);
    EXPECT_NE(json.find("\"queues\": {\n"), std::string::npos);
    const std::string text = SummaryText(r);
    EXPECT_NE(text.find("CPU 2.00 s, 50.0% of it waiting\n"), std::string::npos) << text;
    EXPECT_NE(text.find("  cell cache: 4 boxes a PU, hit ratio 0.600 (3 hits, 2 misses)\n"),
              std::string::npos);
    EXPECT_NE(text.find("  PU             1        10         7         0         4          "
                        "0.250    1.000\n"),
              std::string::npos);
    EXPECT_NE(text.find("     1 PU                10         7         0         4    0.250    "
                        "0.125    1.000\n"),
              std::string::npos);
}

}  // namespace
}  // namespace setmpi
