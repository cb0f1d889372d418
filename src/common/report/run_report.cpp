#include "common/report/run_report.h"

#include <algorithm>

#include <ctime>
#include <initializer_list>
#include <sstream>
#include <type_traits>

#include "common/util/json_writer.h"
#include "set_git_commit.h"
#include "common/util/walk_log.h"

namespace setmpi {
namespace {

double Ratio(double a, double b) { return b != 0.0 ? a / b : 0.0; }

std::string NowIso8601() {
    std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

// The registries of the render's counters: one row per statistic, in the JSON's order. A
// counter added to TraceCounters or RenderStats is reported by adding its row here.
const StatDef<TraceCounters> kKindStats[] = {
    {"rays", ReadMember<&TraceCounters::rays>},
    {"attempted", ReadMember<&TraceCounters::attempted>},
    {"avoided", ReadMember<&TraceCounters::avoided>},
    {"test_hits", ReadMember<&TraceCounters::testHits>},
    {"skipped_by_marks", ReadMember<&TraceCounters::skippedByMarks>},
    {"steps", ReadMember<&TraceCounters::steps>},
    {"steps_per_ray",
     [](const TraceCounters& c) -> StatValue { return Ratio(double(c.steps), double(c.rays)); }},
    {"blank_jumps", ReadMember<&TraceCounters::blankJumps>},
    {"skipped_slices", ReadMember<&TraceCounters::skippedSlices>},
    {"rejected_by_face", ReadMember<&TraceCounters::rejectedByFace>},
    {"cell_levels", ReadMember<&TraceCounters::cellLevels>},
    {"objects_per_ray",
     [](const TraceCounters& c) -> StatValue { return Ratio(double(c.attempted), double(c.rays)); }},
};

// The "rays" object.
const StatDef<RenderStats> kRayStats[] = {
    {"primary", ReadMember<&RenderStats::eye, &TraceCounters::rays>},
    {"primary_hit", ReadMember<&RenderStats::primaryHit>},
    {"shadow", ReadMember<&RenderStats::shadow, &TraceCounters::rays>},
    {"shadow_blocked", ReadMember<&RenderStats::shadowBlocked>},
    {"secondary", ReadMember<&RenderStats::secondary, &TraceCounters::rays>},
    {"secondary_hit", ReadMember<&RenderStats::secondaryHit>},
    {"reflected", ReadMember<&RenderStats::reflected>},
    {"refracted", ReadMember<&RenderStats::refracted>},
    {"total", [](const RenderStats& r) -> StatValue { return r.Total().rays; }},
};

// The "saved" object: rays not traced.
const StatDef<RenderStats> kSavedStats[] = {
    {"shadow_rays_light_behind", ReadMember<&RenderStats::shadowsBehind>},
    {"rays_below_cutoff", ReadMember<&RenderStats::cutoffSaved>},
    {"eye_rays_adaptive_sampling", ReadMember<&RenderStats::adaptiveSaved>},
};

// The "intersections" object, over all kinds.
const StatDef<TraceCounters> kIntersectionStats[] = {
    {"attempted", ReadMember<&TraceCounters::attempted>},
    {"avoided", ReadMember<&TraceCounters::avoided>},
    {"total", [](const TraceCounters& c) -> StatValue { return c.attempted + c.avoided; }},
    {"skipped_by_marks", ReadMember<&TraceCounters::skippedByMarks>},
};

void WriteObject(JsonWriter& w, const char* name, const StatList& stats) {
    w.Key(name).BeginObject();
    stats.WriteFields(w);
    w.EndObject();
}

// An object of a few named counts or measures, in the order given.
void WriteObject(JsonWriter& w, const char* name, std::initializer_list<Stat> fields) {
    StatList stats;
    for (const Stat& f : fields) stats.Add(f.key, f.value);
    WriteObject(w, name, stats);
}

// A statistic summed over the ranks, in rank order.
template <class T>
T SumOverRanks(const RunReport& r, const char* key) {
    T sum = 0;
    for (const RankReport& rr : r.perRank) {
        if constexpr (std::is_same_v<T, double>) {
            sum += rr.stats.Measure(key);
        } else {
            sum += rr.stats.Count(key);
        }
    }
    return sum;
}

// A count's largest value over the ranks.
uint64_t MaxOverRanks(const RunReport& r, const char* key) {
    uint64_t most = 0;
    for (const RankReport& rr : r.perRank) most = std::max(most, rr.stats.Count(key));
    return most;
}

}  // namespace

StatList KindStats(const TraceCounters& c) { return Collect(kKindStats, c); }

void DescribeScene(const Scene& scene, RunReport& report) {
    report.scene = scene.path;
    report.spheres = scene.CountKind(PrimKind::kSphere);
    report.triangles = scene.CountKind(PrimKind::kTriangle);
    report.polygons = scene.CountKind(PrimKind::kPolygon);
    report.cones = scene.CountKind(PrimKind::kCone);
    report.degenerate = scene.nDegenerate;
    report.nPrimitiveIds = scene.NumPrims();
}

std::string StatsJson(const RunReport& r) {
    const TraceCounters total = r.stats.Total();
    const uint64_t nRays = total.rays;
    const uint64_t iTot = total.attempted + total.avoided;
    JsonWriter w;
    w.BeginObject();
    w.Field("schema", 1);
    w.Field("version", std::string(SET_VERSION) + " (" + SET_GIT_COMMIT + ")");
    w.Key("command_line").BeginArray();
    for (const auto& a : r.argv) w.Value(a);
    w.EndArray();
    w.Field("date", NowIso8601());
    w.Field("scene", r.scene);
    w.Field("accel", r.accel);
    w.Field("ranks", r.ranks);
    w.Field("width", r.width);
    w.Field("height", r.height);
    WriteObject(w, "primitives",
                {{"spheres", r.spheres}, {"triangles", r.triangles}, {"polygons", r.polygons},
                 {"cones", r.cones}, {"degenerate_left_out", r.degenerate}});
    WriteObject(w, "rays", Collect(kRayStats, r.stats));
    if (r.error) {
        w.Key("error").BeginObject();
        w.Field("reference", r.settings.referenceExr);
        w.Field("rmse", r.error->rmse);
        w.Field("max_abs", r.error->maxAbs);
        w.Field("psnr_db", r.error->psnrDb);
        w.EndObject();
    }
    if (r.verify) {
        w.Key("verify").BeginObject();
        w.Field("every", r.verify->every);
        w.Field("rays", r.verify->rays);
        w.Field("differ", r.verify->differ);
        w.EndObject();
    }
    WriteObject(w, "saved", Collect(kSavedStats, r.stats));
    WriteObject(w, "intersections", Collect(kIntersectionStats, total));
    w.Key("per_kind").BeginObject();
    WriteObject(w, "eye", KindStats(r.stats.eye));
    WriteObject(w, "shadow", KindStats(r.stats.shadow));
    WriteObject(w, "secondary", KindStats(r.stats.secondary));
    w.EndObject();
    w.Field("objects_per_ray", Ratio(double(total.attempted), double(nRays)));
    w.Field("hit_ratio_pct", 100.0 * Ratio(double(total.testHits), double(iTot)));
    w.Field("filter_ratio",
            Ratio(double(r.nPrimitiveIds) * double(nRays), double(total.attempted)));
    const StructureFacts& st = r.structure;
    w.Field("empty_cells_pct", 100.0 * Ratio(double(st.emptyCells), double(st.cells)));
    WriteObject(w, "slices", {{"x", st.slices[0]}, {"y", st.slices[1]}, {"z", st.slices[2]},
                              {"duplicates_removed", st.duplicatesRemoved}});
    w.Field("cells", st.cells);
    w.Field("bytes", uint64_t(r.accelBytes));
    w.Key("structure").BeginObject();
    for (const auto& [k, v] : st.extra) w.Field(k, v);
    w.EndObject();
    WriteObject(w, "time", {{"load_s", r.loadSeconds}, {"preprocess_s", r.preprocessSeconds},
                            {"trace_s", r.traceSeconds}, {"total_s", r.totalSeconds},
                            {"output_s", r.outputSeconds}});
    w.Key("mpi").BeginObject();
    const MpiReport& m = r.mpi;
    uint64_t messages = m.messages, bytes = m.bytes;
    if (!m.distributed) {
        messages += SumOverRanks<uint64_t>(r, "messages_sent");
        bytes += SumOverRanks<uint64_t>(r, "bytes_sent");
    }
    const double cpuSeconds = SumOverRanks<double>(r, "cpu_s");
    const double idleCpuSeconds = SumOverRanks<double>(r, "idle_cpu_s");
    const uint64_t cacheHits = SumOverRanks<uint64_t>(r, "cache_hits");
    const uint64_t cacheMisses = SumOverRanks<uint64_t>(r, "cache_misses");
    w.Field("messages", messages);
    w.Field("bytes", bytes);
    w.Field("hops", m.hops);
    if (m.distributed) {
        w.Field("layout", m.layout);
        w.Field("scheme", m.scheme);
        w.Field("topology", m.topology);
        w.Field("roles", m.roles);
        w.Field("schedule", m.schedule);
        w.Field("controller", m.controller);
        w.Field("storage", m.storage);
        w.Field("aus", uint64_t(m.aus));
        w.Field("aus_used", uint64_t(m.ausUsed));
        w.Field("aus_empty", uint64_t(m.aus - m.ausUsed));
        w.Field("messages_per_ray", Ratio(double(m.messages), double(r.stats.Total().rays)));
        w.Field("hops_per_message", Ratio(double(m.hops), double(m.messages)));
        w.Field("cpu_s", cpuSeconds);
        w.Field("idle_cpu_s", idleCpuSeconds);
        w.Field("idle_cpu_share", Ratio(idleCpuSeconds, cpuSeconds));
        w.Key("cache").BeginObject();
        w.Field("cells", uint64_t(m.cacheCells));
        w.Field("hits", cacheHits);
        w.Field("misses", cacheMisses);
        w.Field("hit_ratio", Ratio(double(cacheHits), double(cacheHits + cacheMisses)));
        w.Field("evictions", SumOverRanks<uint64_t>(r, "cache_evictions"));
        w.Field("budget_bytes", m.cacheBytes);
        w.EndObject();
        w.Key("node_memory").BeginObject();
        w.Field("limit_bytes", m.nodeMemoryBytes);
        w.Field("preset", m.nodeMemoryName);
        w.Field("pu_kept_bytes_max", MaxOverRanks(r, "kept_bytes"));
        w.Field("pu_cache_peak_bytes_max", MaxOverRanks(r, "cache_peak_bytes"));
        w.Field("au_bytes_max", MaxOverRanks(r, "au_bytes"));
        w.EndObject();
        if (m.hotSlicesAsked > 0) {
            // The slices whose faces the AUs reported most (--hot-slices).
            w.Key("slices").BeginObject();
            w.Field("candidates", m.sliceCandidates);
            w.Field("with_candidates", m.slicesWithCandidates);
            w.Key("hottest").BeginArray();
            for (const MpiReport::HotSlice& h : m.hotSlices) {
                w.BeginObject();
                w.Field("slice", h.slice);
                w.Field("axis", std::string(1, kAxisName[h.axis]));
                w.Field("index", uint64_t(h.index));
                w.Field("position", double(h.position));
                w.Field("au", uint64_t(h.au));
                w.Field("candidates", h.candidates);
                w.Field("share", Ratio(double(h.candidates), double(m.sliceCandidates)));
                w.EndObject();
            }
            w.EndArray();
            w.EndObject();
        }
        w.Key("hop_histogram").BeginArray();
        for (uint64_t h : m.hopHistogram) w.Value(h);
        w.EndArray();
        w.Key("imbalance").BeginObject();
        w.Field("pu_rays", m.imbalancePu);
        w.Field("au_requests", m.imbalanceAu);
        w.Field("pu_busy", m.imbalancePuBusy);
        w.Field("au_busy", m.imbalanceAuBusy);
        w.EndObject();
        if (!m.model.empty()) {
            w.Key("model").BeginObject();
            w.Field("machine", m.model);
            w.Field("this_run_s", m.modelHereSeconds);
            w.Key("cube_s").BeginArray();
            for (double x : m.modelSeconds) w.Value(x);
            w.EndArray();
            w.EndObject();
        }
    }
    w.Key("per_rank").BeginArray();
    for (const RankReport& rr : r.perRank) {
        w.BeginObject();
        w.Field("rank", rr.rank);
        w.Field("role", rr.role);
        rr.stats.WriteFields(w);
        w.EndObject();
    }
    w.EndArray();
    w.Key("links").BeginArray();
    for (const LinkReport& l : m.links) {
        w.BeginObject();
        w.Field("a", uint64_t(l.a));
        w.Field("b", uint64_t(l.b));
        w.Field("messages", l.messages);
        w.Field("bytes", l.bytes);
        w.EndObject();
    }
    w.EndArray();
    w.EndObject();
    w.EndObject();
    return w.Str();
}

std::string SummaryText(const RunReport& r) {
    const TraceCounters total = r.stats.Total();
    std::ostringstream out;
    char line[256];
    std::snprintf(line, sizeof line, "%s: %s, %d rank(s), %dx%d, %llu primitives\n",
                  r.scene.c_str(), r.accel.c_str(), r.ranks, r.width, r.height,
                  (unsigned long long)r.nPrimitiveIds);
    out << line;
    std::snprintf(line, sizeof line,
                  "  rays: %llu primary (%llu hit), %llu shadow (%llu blocked), %llu secondary\n",
                  (unsigned long long)r.stats.eye.rays, (unsigned long long)r.stats.primaryHit,
                  (unsigned long long)r.stats.shadow.rays,
                  (unsigned long long)r.stats.shadowBlocked,
                  (unsigned long long)r.stats.secondary.rays);
    out << line;
    std::snprintf(line, sizeof line,
                  "  tests: %llu attempted, %llu avoided, %.2f objects/ray, %.2f steps/ray\n",
                  (unsigned long long)total.attempted, (unsigned long long)total.avoided,
                  Ratio(double(total.attempted), double(total.rays)),
                  Ratio(double(total.steps), double(total.rays)));
    out << line;
    std::snprintf(line, sizeof line,
                  "  time: load %.3fs, preprocess %.3fs, trace %.3fs (%.2f Mrays/s), total %.3fs\n",
                  r.loadSeconds, r.preprocessSeconds, r.traceSeconds,
                  Ratio(double(total.rays), r.traceSeconds) * 1e-6, r.totalSeconds);
    out << line;
    if (r.mpi.distributed) {
        const MpiReport& m = r.mpi;
        const double cpuSeconds = SumOverRanks<double>(r, "cpu_s");
        const double idleCpuSeconds = SumOverRanks<double>(r, "idle_cpu_s");
        const uint64_t cacheHits = SumOverRanks<uint64_t>(r, "cache_hits");
        const uint64_t cacheMisses = SumOverRanks<uint64_t>(r, "cache_misses");
        std::snprintf(line, sizeof line,
                      "  mpi: %s scheme, %s, %s roles%s%s; %llu messages end to end (%.3f per ray), "
                      "%.1f MB, %.2f hops each\n",
                      m.scheme.c_str(), m.topology.c_str(), m.roles.c_str(),
                      m.scheme == "cached" ? "" : ", ", m.scheme == "cached" ? "" : m.storage.c_str(),
                      (unsigned long long)m.messages, Ratio(double(m.messages), double(total.rays)),
                      double(m.bytes) / 1e6, Ratio(double(m.hops), double(m.messages)));
        out << line;
        std::snprintf(line, sizeof line,
                      "  load imbalance (max / mean): PU rays %.2f, AU requests %.2f; CPU %.2f s, "
                      "%.1f%% of it waiting\n",
                      m.imbalancePu, m.imbalanceAu, cpuSeconds,
                      100.0 * Ratio(idleCpuSeconds, cpuSeconds));
        out << line;
        if (m.cacheCells > 0) {
            std::snprintf(line, sizeof line, "  cell cache: %d boxes a PU, hit ratio %.3f (%llu hits, %llu misses)\n",
                          m.cacheCells, Ratio(double(cacheHits), double(cacheHits + cacheMisses)),
                          (unsigned long long)cacheHits, (unsigned long long)cacheMisses);
            out << line;
        }
        if (m.hotSlicesAsked > 0 && !m.hotSlices.empty()) {
            std::string hot = "  hottest slices (share of the AUs' candidates):";
            for (size_t i = 0; i < m.hotSlices.size() && i < 5; ++i) {
                const MpiReport::HotSlice& h = m.hotSlices[i];
                std::snprintf(line, sizeof line, "%s %c[%u] at %.4g on AU %d %.1f%%", i ? "," : "",
                              kAxisName[h.axis], h.index, double(h.position), h.au,
                              100.0 * Ratio(double(h.candidates), double(m.sliceCandidates)));
                hot += line;
            }
            std::snprintf(line, sizeof line, "; %llu of the slices drew any\n",
                          (unsigned long long)m.slicesWithCandidates);
            out << hot << line;
        }
        // Per role, then per rank.
        std::vector<std::string> roles;
        for (const RankReport& rr : r.perRank) {
            if (std::find(roles.begin(), roles.end(), rr.role) == roles.end()) roles.push_back(rr.role);
        }
        out << "  role       ranks      rays  requests sent served  messages  busy s (mean)    cpu s\n";
        for (const std::string& role : roles) {
            uint64_t n = 0, rays = 0, sent = 0, served = 0, msgs = 0;
            double busy = 0, cpu = 0;
            for (const RankReport& rr : r.perRank) {
                if (rr.role != role) continue;
                const StatList& st = rr.stats;
                ++n, rays += st.Count("rays"), sent += st.Count("requests_sent");
                served += st.Count("requests_served"), msgs += st.Count("messages_sent");
                busy += st.Measure("busy_s"), cpu += st.Measure("cpu_s");
            }
            std::snprintf(line, sizeof line, "  %-10s %5llu %9llu %9llu %9llu %9llu %14.3f %8.3f\n",
                          role.c_str(), (unsigned long long)n, (unsigned long long)rays,
                          (unsigned long long)sent, (unsigned long long)served,
                          (unsigned long long)msgs, busy / double(n), cpu);
            out << line;
        }
        out << "  rank role          rays  requests sent served  messages   busy s   idle s    cpu s\n";
        for (const RankReport& rr : r.perRank) {
            const StatList& st = rr.stats;
            std::snprintf(line, sizeof line, "  %4d %-10s %9llu %9llu %9llu %9llu %8.3f %8.3f %8.3f\n",
                          rr.rank, rr.role.c_str(), (unsigned long long)st.Count("rays"),
                          (unsigned long long)st.Count("requests_sent"),
                          (unsigned long long)st.Count("requests_served"),
                          (unsigned long long)st.Count("messages_sent"), st.Measure("busy_s"),
                          st.Measure("idle_s"), st.Measure("cpu_s"));
            out << line;
        }
        if (!m.model.empty()) {
            std::snprintf(line, sizeof line, "  --model %s: this run %.3f s; on 2^d nodes:", m.model.c_str(),
                          m.modelHereSeconds);
            out << line;
            for (size_t d = 0; d < m.modelSeconds.size(); ++d) {
                std::snprintf(line, sizeof line, " d=%zu %.3g s", d + 1, m.modelSeconds[d]);
                out << line;
            }
            out << "\n";
        }
    }
    if (r.verify) {
        std::snprintf(line, sizeof line,
                      "  verified against brute force: 1 eye ray in %llu (%llu rays), all the same hits\n",
                      (unsigned long long)r.verify->every, (unsigned long long)r.verify->rays);
        out << line;
    }
    if (r.error) {
        std::snprintf(line, sizeof line, "  error against %s: RMSE %.5f, max %.4f, PSNR %.2f dB\n",
                      r.settings.referenceExr.c_str(), r.error->rmse, r.error->maxAbs,
                      r.error->psnrDb);
        out << line;
    }
    return out.str();
}

}  // namespace setmpi
