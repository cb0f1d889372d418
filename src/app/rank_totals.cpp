#include "app/rank_totals.h"

#include <algorithm>
#include <thread>

#include "common/util/byte_pack.h"
#include "common/util/errors.h"
#include "dist/hypercube.h"
#include "dist/ipsc_model.h"

namespace setmpi {
namespace {

double MaxOverMean(const std::vector<double>& v) {
    if (v.empty()) return 0;
    double sum = 0, mx = 0;
    for (double x : v) {
        sum += x;
        mx = std::max(mx, x);
    }
    return sum > 0 ? mx / (sum / double(v.size())) : 0;
}

// The boxes or slices a rank's walks visited: the AU's for the requests it served, and a PU's
// own through the boxes it has cached.
uint64_t StepsWalked(const RankTotals& t) { return t.render.Total().steps + t.au.store.steps; }

// The intersection tests a rank made: its own rays', and with --intersect-tree the shares it
// tested for other PUs.
uint64_t TestsMade(const RankTotals& t) { return t.render.Total().attempted + t.pu.treeTests; }

double Mean(double sum, uint64_t samples) { return samples ? sum / double(samples) : 0; }

// The registry of a rank's statistics: one row per per_rank field of the JSON, in its order.
// A counter added to PuCounters, AuRoleCounters or RouterStats (which travel to the host as
// plain data in RankTotals) is reported by adding its row here.
const StatDef<RankTotals> kRankStats[] = {
    {"rays", [](const RankTotals& t) -> StatValue { return t.render.Total().rays; }},
    {"requests_served", ReadMember<&RankTotals::au, &AuRoleCounters::store, &AuCounters::requests>},
    {"messages_sent", ReadMember<&RankTotals::router, &RouterStats::sends>},
    {"bytes_sent", ReadMember<&RankTotals::router, &RouterStats::sendBytes>},
    {"busy_s", ReadMember<&RankTotals::busy>},
    // A distributed run only, from here on.
    {"idle_s", ReadMember<&RankTotals::idle>, false},
    {"cpu_s", ReadMember<&RankTotals::cpu>, false},
    {"idle_cpu_s", ReadMember<&RankTotals::idleCpu>, false},
    {"own_messages", ReadMember<&RankTotals::router, &RouterStats::ownMessages>, false},
    {"own_bytes", ReadMember<&RankTotals::router, &RouterStats::ownBytes>, false},
    {"forwards", ReadMember<&RankTotals::router, &RouterStats::forwards>, false},
    {"start_rays", ReadMember<&RankTotals::pu, &PuCounters::startRays>, false},
    {"requests_sent", ReadMember<&RankTotals::pu, &PuCounters::requests>, false},
    {"requests_local", ReadMember<&RankTotals::pu, &PuCounters::localRequests>, false},
    {"request_messages", ReadMember<&RankTotals::pu, &PuCounters::requestMessages>, false},
    {"tests", [](const RankTotals& t) -> StatValue { return TestsMade(t); }, false},
    {"steps", [](const RankTotals& t) -> StatValue { return StepsWalked(t); }, false},
    {"queues/input_max", ReadMember<&RankTotals::pu, &PuCounters::inputQueueMax>, false},
    {"queues/input_mean",
     [](const RankTotals& t) -> StatValue { return Mean(t.pu.inputQueueSum, t.pu.samples); }, false},
    {"queues/wait_max", ReadMember<&RankTotals::pu, &PuCounters::waitQueueMax>, false},
    {"queues/wait_mean",
     [](const RankTotals& t) -> StatValue { return Mean(t.pu.waitQueueSum, t.pu.samples); }, false},
    {"queues/requests_max", ReadMember<&RankTotals::au, &AuRoleCounters::queueMax>, false},
    {"queues/requests_mean",
     [](const RankTotals& t) -> StatValue { return Mean(t.au.queueSum, t.au.samples); }, false},
    {"au_faces", ReadMember<&RankTotals::auFaces>, false},
    {"au_slices", ReadMember<&RankTotals::auSlices>, false},
    {"au_bytes", ReadMember<&RankTotals::auBytes>, false},
    {"cache_hits", ReadMember<&RankTotals::pu, &PuCounters::cacheHits>, false},
    {"cache_misses", ReadMember<&RankTotals::pu, &PuCounters::cacheMisses>, false},
    {"cache_evictions", ReadMember<&RankTotals::pu, &PuCounters::cacheEvictions>, false},
    {"cache_peak_bytes", ReadMember<&RankTotals::pu, &PuCounters::cachePeakBytes>, false},
    {"kept_bytes", ReadMember<&RankTotals::pu, &PuCounters::keptBytes>, false},
    {"box_requests", ReadMember<&RankTotals::pu, &PuCounters::boxRequests>, false},
    {"boxes_served", ReadMember<&RankTotals::au, &AuRoleCounters::store, &AuCounters::boxesServed>,
     false},
    {"tree_jobs", ReadMember<&RankTotals::pu, &PuCounters::treeJobs>, false},
    {"tree_candidates", ReadMember<&RankTotals::pu, &PuCounters::treeCandidates>, false},
    {"tree_shares", ReadMember<&RankTotals::pu, &PuCounters::treeShares>, false},
    {"tree_tests", ReadMember<&RankTotals::pu, &PuCounters::treeTests>, false},
};

}  // namespace

RankReport DescribeRank(const RankTotals& t, const std::string& role, bool distributed) {
    RankReport rr;
    rr.rank = t.rank;
    rr.role = role;
    rr.stats = Collect(kRankStats, t, distributed);
    return rr;
}

// RankTotals in their wire order, for both directions: `io` is a BytePacker or a ByteReader.
template <class Io, class Totals>
void TotalsFields(Io& io, Totals& t) {
    auto& s = t.router;  // not trivially copyable: field by field
    io.Fields(t.rank, t.roles, t.busy, t.idle, t.cpu, t.idleCpu);
    io.Fields(s.sends, s.sendBytes, s.ownMessages, s.ownBytes, s.forwards, s.forwardBytes,
              s.received, s.receivedHops, s.hopHistogram, s.toRank);
    io.Fields(t.render, t.pu, t.au, t.auFaces, t.auBytes, t.auSlices, t.slices);
}

std::vector<char> PackTotals(const RankTotals& t) {
    BytePacker p;
    TotalsFields(p, t);
    return p.bytes;
}

RankTotals UnpackTotals(const std::vector<char>& bytes) {
    ByteReader r(bytes);
    RankTotals t;
    TotalsFields(r, t);
    return t;
}


const char* Name(Topology t) { return t == Topology::kFull ? "full" : "hypercube"; }
const char* Name(Roles r) { return r == Roles::kMerged ? "merged" : "split"; }
const char* Name(Scheme s) { return s == Scheme::kCached ? "cached" : "requests"; }

const char* Name(Schedule s) { return s == Schedule::kRoundRobin ? "round-robin" : "on-demand"; }
const char* Name(Controller c) {
    return c == Controller::kHost ? "host" : c == Controller::kRank ? "rank" : "replicated";
}

// Fills the distributed part of the report from every rank's totals, and checks the counts.
void SummariseRun(const std::vector<RankTotals>& all, const RankLayout& layout, const Options& o,
               const SliceStorage& storage, uint64_t raysReported, RunReport& report) {
    MpiReport& m = report.mpi;
    m.distributed = true;
    m.layout = layout.Describe();
    m.scheme = Name(o.dist.scheme);
    m.topology = Name(o.dist.topology);
    m.roles = Name(o.dist.roles);
    m.schedule = Name(o.dist.schedule);
    m.controller = Name(o.dist.controller);
    m.storage = storage.Describe();
    m.aus = storage.NumAus();
    m.cacheCells = o.dist.cacheCells;
    m.nodeMemoryBytes = o.dist.nodeMemoryBytes;
    m.nodeMemoryName = o.dist.nodeMemoryName;
    m.cacheBytes = o.dist.cacheBytes;
    m.hotSlicesAsked = o.dist.hotSlices;
    m.ausUsed = storage.UnitsUsed();
    m.hopHistogram.assign(size_t(CubeDimension(layout.size) + 1), 0);
    std::vector<LinkCount> links(size_t(layout.size) * size_t(layout.size));
    std::vector<double> puRays, auReq, puBusy, auBusy;
    uint64_t requestsSent = 0, requestsServed = 0;
    RenderStats stats;
    for (const RankTotals& t : all) {
        m.messages += t.router.ownMessages;
        m.bytes += t.router.ownBytes;
        m.hops += t.router.receivedHops;
        for (size_t h = 0; h < t.router.hopHistogram.size() && h < m.hopHistogram.size(); ++h) {
            m.hopHistogram[h] += t.router.hopHistogram[h];
        }
        for (int to = 0; to < layout.size; ++to) {
            const int a = std::min(t.rank, to), b = std::max(t.rank, to);
            LinkCount& l = links[size_t(a) * size_t(layout.size) + size_t(b)];
            l.messages += t.router.toRank[size_t(to)].messages;
            l.bytes += t.router.toRank[size_t(to)].bytes;
        }
        stats += t.render;
        const RankReport rr = DescribeRank(t, layout.RoleName(t.rank), true);
        for (const SliceCount& c : t.slices) {
            m.hotSlices.push_back(MpiReport::HotSlice{c.slice, storage.AxisOf(c.slice),
                                                      storage.IndexOf(c.slice), c.position,
                                                      storage.AuOf(c.slice), c.candidates});
            m.sliceCandidates += c.candidates;
            ++m.slicesWithCandidates;
        }
        report.perRank.push_back(rr);
        if (t.roles & kRolePu) {
            puRays.push_back(double(t.render.Total().rays));
            puBusy.push_back(t.busy);
        }
        if (t.roles & kRoleAu) {
            auReq.push_back(double(t.au.store.requests));
            auBusy.push_back(t.busy);
        }
        requestsSent += t.pu.requests;
        requestsServed += t.au.store.requests;
    }
    // The hottest first (ties by slice number), as many as asked for.
    std::sort(m.hotSlices.begin(), m.hotSlices.end(),
              [](const MpiReport::HotSlice& p, const MpiReport::HotSlice& q) {
                  return p.candidates != q.candidates ? p.candidates > q.candidates : p.slice < q.slice;
              });
    if (m.hotSlices.size() > size_t(o.dist.hotSlices)) m.hotSlices.resize(size_t(o.dist.hotSlices));
    for (int a = 0; a < layout.size; ++a) {
        for (int b = a + 1; b < layout.size; ++b) {
            const LinkCount& l = links[size_t(a) * size_t(layout.size) + size_t(b)];
            if (l.messages) m.links.push_back(LinkReport{a, b, l.messages, l.bytes});
        }
    }
    m.imbalancePu = MaxOverMean(puRays);
    m.imbalanceAu = MaxOverMean(auReq);
    m.imbalancePuBusy = MaxOverMean(puBusy);
    m.imbalanceAuBusy = MaxOverMean(auBusy);
    // No ray lost, none duplicated: the rays the results carried are the rays the PUs
    // counted, and every request sent was served once.
    if (raysReported != stats.Total().rays || requestsSent != requestsServed) {
        throw RuntimeFailure("the end-of-run counts disagree: results carried " +
                             std::to_string(raysReported) + " rays, the PUs traced " +
                             std::to_string(stats.Total().rays) + "; requests sent " +
                             std::to_string(requestsSent) + ", served " + std::to_string(requestsServed));
    }
    report.stats = stats;
}

// The iPSC model's prediction from the measured counts (docs/ipsc-model.md).
void ModelRun(const std::vector<RankTotals>& all, const RankLayout& layout, const Options& o,
              MpiReport& m) {
    if (o.dist.model.empty()) return;
    std::vector<RankWork> work;
    for (const RankTotals& t : all) {
        RankWork w;
        w.rank = t.rank;
        w.role = layout.RoleName(t.rank);
        w.messagesSent = t.router.sends;
        w.bytesSent = t.router.sendBytes;
        w.forwards = t.router.forwards;
        w.bytesForwarded = t.router.forwardBytes;
        const TraceCounters traced = t.render.Total();
        w.tests = TestsMade(t);
        w.steps = StepsWalked(t);
        w.raysShaded = traced.rays;
        w.requestsServed = t.au.store.requests;
        w.trees = t.pu.startRays;
        w.busySeconds = t.busy;
        w.idleSeconds = t.idle;
        work.push_back(w);
    }
    MachineModel machine;
    const bool here = o.dist.model == "here";
    if (here) {
        // ParseOptions refuses --model here without seven to nine costs.
        const std::vector<double>& c = o.dist.modelCosts;
        // This machine: the ranks share its cores (the iPSC had a processor per node).
        machine = CalibratedModel(c[0], c[1], c[2], c[3], c[4], c[5], c[6],
                                  int(std::max(1u, std::thread::hardware_concurrency())),
                                  c.size() > 7 ? c[7] : 0.0, c.size() > 8 ? c[8] : 0.0);
    } else {
        machine = IpscModel(o.dist.model);
    }
    m.model = machine.name;
    m.modelHereSeconds = PredictRunTime(work, machine).seconds;
    for (int d = 1; d <= 7; ++d) m.modelSeconds.push_back(ProjectToCube(work, machine, d).seconds);
}

}  // namespace setmpi
