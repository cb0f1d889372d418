#include "common/report/run_report.h"

#include <algorithm>

#include <ctime>
#include <sstream>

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

void KindCounters(JsonWriter& w, const char* name, const TraceCounters& c) {
    w.Key(name).BeginObject();
    w.Field("rays", c.rays);
    w.Field("attempted", c.attempted);
    w.Field("avoided", c.avoided);
    w.Field("test_hits", c.testHits);
    w.Field("skipped_by_marks", c.skippedByMarks);
    w.Field("steps", c.steps);
    w.Field("steps_per_ray", Ratio(double(c.steps), double(c.rays)));
    w.Field("blank_jumps", c.blankJumps);
    w.Field("skipped_slices", c.skippedSlices);
    w.Field("rejected_by_face", c.rejectedByFace);
    w.Field("objects_per_ray", Ratio(double(c.attempted), double(c.rays)));
    w.EndObject();
}

}  // namespace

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
    w.Key("primitives").BeginObject();
    w.Field("spheres", r.spheres);
    w.Field("triangles", r.triangles);
    w.Field("polygons", r.polygons);
    w.Field("cones", r.cones);
    w.Field("degenerate_left_out", r.degenerate);
    w.EndObject();
    w.Key("rays").BeginObject();
    w.Field("primary", r.stats.eye.rays);
    w.Field("primary_hit", r.stats.primaryHit);
    w.Field("shadow", r.stats.shadow.rays);
    w.Field("shadow_blocked", r.stats.shadowBlocked);
    w.Field("secondary", r.stats.secondary.rays);
    w.Field("secondary_hit", r.stats.secondaryHit);
    w.Field("reflected", r.stats.reflected);
    w.Field("refracted", r.stats.refracted);
    w.Field("total", nRays);
    w.EndObject();
    if (r.error) {
        w.Key("error").BeginObject();
        w.Field("reference", r.options.referenceExr);
        w.Field("rmse", r.error->rmse);
        w.Field("max_abs", r.error->maxAbs);
        w.Field("psnr_db", r.error->psnrDb);
        w.EndObject();
    }
    w.Key("saved").BeginObject();
    w.Field("shadow_rays_light_behind", r.stats.shadowsBehind);
    w.Field("rays_below_cutoff", r.stats.cutoffSaved);
    w.Field("eye_rays_adaptive_sampling", r.stats.adaptiveSaved);
    w.EndObject();
    w.Key("intersections").BeginObject();
    w.Field("attempted", total.attempted);
    w.Field("avoided", total.avoided);
    w.Field("total", iTot);
    w.Field("skipped_by_marks", total.skippedByMarks);
    w.EndObject();
    w.Key("per_kind").BeginObject();
    KindCounters(w, "eye", r.stats.eye);
    KindCounters(w, "shadow", r.stats.shadow);
    KindCounters(w, "secondary", r.stats.secondary);
    w.EndObject();
    w.Field("objects_per_ray", Ratio(double(total.attempted), double(nRays)));
    w.Field("hit_ratio_pct", 100.0 * Ratio(double(total.testHits), double(iTot)));
    w.Field("filter_ratio",
            Ratio(double(r.nPrimitiveIds) * double(nRays), double(total.attempted)));
    const StructureFacts& st = r.structure;
    w.Field("empty_cells_pct", 100.0 * Ratio(double(st.emptyCells), double(st.cells)));
    w.Key("slices").BeginObject();
    w.Field("x", st.slices[0]);
    w.Field("y", st.slices[1]);
    w.Field("z", st.slices[2]);
    w.Field("duplicates_removed", st.duplicatesRemoved);
    w.EndObject();
    w.Field("cells", st.cells);
    w.Field("bytes", uint64_t(r.accelBytes));
    w.Key("structure").BeginObject();
    for (const auto& [k, v] : st.extra) w.Field(k, v);
    w.EndObject();
    w.Key("time").BeginObject();
    w.Field("load_s", r.loadSeconds);
    w.Field("preprocess_s", r.preprocessSeconds);
    w.Field("trace_s", r.traceSeconds);
    w.Field("total_s", r.totalSeconds);
    w.Field("output_s", r.outputSeconds);
    w.EndObject();
    w.Key("mpi").BeginObject();
    const MpiReport& m = r.mpi;
    uint64_t messages = m.messages, bytes = m.bytes;
    if (!m.distributed) {
        for (const RankReport& rr : r.perRank) {
            messages += rr.messagesSent;
            bytes += rr.bytesSent;
        }
    }
    w.Field("messages", messages);
    w.Field("bytes", bytes);
    w.Field("hops", m.hops);
    if (m.distributed) {
        w.Field("layout", m.layout);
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
        w.Field("cpu_s", m.cpuSeconds);
        w.Field("idle_cpu_s", m.idleCpuSeconds);
        w.Field("idle_cpu_share", Ratio(m.idleCpuSeconds, m.cpuSeconds));
        w.Key("cache").BeginObject();
        w.Field("cells", uint64_t(m.cacheCells));
        w.Field("hits", m.cacheHits);
        w.Field("misses", m.cacheMisses);
        w.Field("hit_ratio", Ratio(double(m.cacheHits), double(m.cacheHits + m.cacheMisses)));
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
        w.Field("rays", rr.rays);
        w.Field("requests_served", rr.requestsServed);
        w.Field("messages_sent", rr.messagesSent);
        w.Field("bytes_sent", rr.bytesSent);
        w.Field("busy_s", rr.busySeconds);
        if (m.distributed) {
            w.Field("idle_s", rr.idleSeconds);
            w.Field("cpu_s", rr.cpuSeconds);
            w.Field("idle_cpu_s", rr.idleCpuSeconds);
            w.Field("own_messages", rr.ownMessages);
            w.Field("own_bytes", rr.ownBytes);
            w.Field("forwards", rr.forwards);
            w.Field("start_rays", rr.startRays);
            w.Field("requests_sent", rr.requestsSent);
            w.Field("requests_local", rr.localRequests);
            w.Field("request_messages", rr.requestMessages);
            w.Field("tests", rr.tests);
            w.Field("steps", rr.steps);
            w.Key("queues").BeginObject();
            w.Field("input_max", rr.inputQueueMax);
            w.Field("input_mean", rr.inputQueueMean);
            w.Field("wait_max", rr.waitQueueMax);
            w.Field("wait_mean", rr.waitQueueMean);
            w.Field("requests_max", rr.requestQueueMax);
            w.Field("requests_mean", rr.requestQueueMean);
            w.EndObject();
            w.Field("au_faces", rr.auFaces);
            w.Field("au_slices", rr.auSlices);
            w.Field("au_bytes", rr.auBytes);
            w.Field("cache_hits", rr.cacheHits);
            w.Field("cache_misses", rr.cacheMisses);
            w.Field("box_requests", rr.boxRequests);
            w.Field("boxes_served", rr.boxesServed);
        }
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
        std::snprintf(line, sizeof line,
                      "  mpi: %s, %s roles, %s; %llu messages end to end (%.3f per ray), %.1f MB, "
                      "%.2f hops each\n",
                      m.topology.c_str(), m.roles.c_str(), m.storage.c_str(),
                      (unsigned long long)m.messages, Ratio(double(m.messages), double(total.rays)),
                      double(m.bytes) / 1e6, Ratio(double(m.hops), double(m.messages)));
        out << line;
        std::snprintf(line, sizeof line,
                      "  load imbalance (max / mean): PU rays %.2f, AU requests %.2f; CPU %.2f s, "
                      "%.1f%% of it waiting\n",
                      m.imbalancePu, m.imbalanceAu, m.cpuSeconds,
                      100.0 * Ratio(m.idleCpuSeconds, m.cpuSeconds));
        out << line;
        if (m.cacheCells > 0) {
            std::snprintf(line, sizeof line, "  cell cache: %d boxes a PU, hit ratio %.3f (%llu hits, %llu misses)\n",
                          m.cacheCells, Ratio(double(m.cacheHits), double(m.cacheHits + m.cacheMisses)),
                          (unsigned long long)m.cacheHits, (unsigned long long)m.cacheMisses);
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
                ++n, rays += rr.rays, sent += rr.requestsSent, served += rr.requestsServed;
                msgs += rr.messagesSent, busy += rr.busySeconds, cpu += rr.cpuSeconds;
            }
            std::snprintf(line, sizeof line, "  %-10s %5llu %9llu %9llu %9llu %9llu %14.3f %8.3f\n",
                          role.c_str(), (unsigned long long)n, (unsigned long long)rays,
                          (unsigned long long)sent, (unsigned long long)served,
                          (unsigned long long)msgs, busy / double(n), cpu);
            out << line;
        }
        out << "  rank role          rays  requests sent served  messages   busy s   idle s    cpu s\n";
        for (const RankReport& rr : r.perRank) {
            std::snprintf(line, sizeof line, "  %4d %-10s %9llu %9llu %9llu %9llu %8.3f %8.3f %8.3f\n",
                          rr.rank, rr.role.c_str(), (unsigned long long)rr.rays,
                          (unsigned long long)rr.requestsSent, (unsigned long long)rr.requestsServed,
                          (unsigned long long)rr.messagesSent, rr.busySeconds, rr.idleSeconds,
                          rr.cpuSeconds);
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
    if (r.error) {
        std::snprintf(line, sizeof line, "  error against %s: RMSE %.5f, max %.4f, PSNR %.2f dB\n",
                      r.options.referenceExr.c_str(), r.error->rmse, r.error->maxAbs,
                      r.error->psnrDb);
        out << line;
    }
    return out.str();
}

}  // namespace setmpi
