// The distributed run's protocols (src/host, src/pu, src/au over src/dist/router.cpp) in one
// process: every rank's Node stepped in turn over queues, for several rank layouts, storage
// schemes, schedules, batch sizes and rays in flight. The image (bit for bit), the hit map and
// the ray counts must equal the single-process render with SET; every start ray must come back
// once; a neighbour-only topology must carry every message between neighbours only.
#include "app/node.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/factory/accel_factory.h"
#include "common/util/errors.h"
#include "app/rank_roles.h"
#include "app/settings.h"
#include "host/set_distribution.h"
#include "common/set/tracer.h"
#include "dist/brick_transfer.h"
#include "dist/hypercube.h"
#include "support/inproc_transport.h"
#include "support/single_render.h"
#include "common/render/render.h"
#include "common/scene/setup.h"

namespace setmpi {
namespace {

struct Distributed {
    FrameBuffers buffers;
    RenderStats stats;  // summed over the PUs
    uint64_t raysReported = 0, received = 0;
    uint64_t requests = 0, served = 0;  // <ray, window> requests sent by PUs, served by AUs
    uint64_t cacheHits = 0, boxRequests = 0, evictions = 0;
    uint64_t treeJobs = 0, treeShares = 0;  // --intersect-tree
    RankLayout layout;
    Scheme scheme = Scheme::kCached;
    std::vector<RouterStats> routers;
};

Distributed RenderDistributed(const Scene& scene, const Options& o, int np) {
    const FrameSpec frame = CameraFrame(scene, o.scene.spd);
    Distributed d;
    d.scheme = o.dist.scheme;
    d.layout = RankLayout::Make(np, o.dist);
    d.buffers.Resize(frame.GridWidth(), frame.GridHeight(), o.render.aovCost);
    testutil::InProcNetwork net(np);
    std::vector<std::unique_ptr<testutil::InProcTransport>> transports;
    std::vector<std::unique_ptr<Router>> routers;
    std::vector<SetDistribution> parts;
    std::vector<RankRoles> roles;
    const bool cached = o.dist.scheme == Scheme::kCached;
    // The cached scheme's set-up as ShareBricks does it: built once, each PU's copy from bytes.
    std::vector<std::unique_ptr<SetTracer>> tracers(static_cast<size_t>(np));
    std::vector<char> packed;
    // The request scheme's, as ShareStructure does it: the common part once, each AU's faces
    // cut by itself, every AU's box to every rank.
    SetDistribution common;
    std::vector<std::vector<BrickFace>> unitFaces;
    if (cached) {
        const SetTracer built(scene, o.accel.set, SetStructure::DeferSlices{});
        packed = PackBricks(built.Bricks(), built.ChosenBrickGrid());
    } else {
        common = DistributeSet(scene, o.accel.set, o.dist, int(d.layout.aus.size()));
        for (size_t unit = 0; unit < d.layout.aus.size(); ++unit) {
            common.unitBoxes.push_back(CutUnitShare(common, int(unit)));
            unitFaces.push_back(std::move(common.facesPerAu[unit]));
            common.facesPerAu[unit].clear();
        }
    }
    for (int r = 0; r < np; ++r) {
        transports.push_back(std::make_unique<testutil::InProcTransport>(net, r));
        routers.push_back(std::make_unique<Router>(*transports.back(), o.dist.topology));
        if (cached) {
            BrickGrid grid;
            BrickIndex bricks = UnpackBricks(packed, grid);
            tracers[size_t(r)] = std::make_unique<SetTracer>(scene, o.accel.set, std::move(bricks), grid);
            parts.emplace_back();
        } else {
            parts.push_back(common);
            const int unit = d.layout.auIndex[size_t(r)];
            if (unit >= 0) parts.back().facesPerAu[size_t(unit)] = unitFaces[size_t(unit)];
        }
    }
    for (int r = 0; r < np; ++r) {
        FrameBuffers* host = r == 0 ? &d.buffers : nullptr;
        roles.push_back(cached ? MakeCachedRoles(*routers[size_t(r)], d.layout, o, scene, frame,
                                                 tracers[size_t(r)].get(), host, nullptr)
                               : MakeRankRoles(*routers[size_t(r)], d.layout, o, scene, frame,
                                               parts[size_t(r)], host, nullptr));
    }
    if (o.dist.cacheCells > 0 || o.dist.cacheBytes > 0) {
        std::vector<UnitLayout> layouts;
        for (int au : d.layout.aus) layouts.push_back(UnpackLayout(PackLayout(LayoutOf(*roles[size_t(au)].store))));
        for (auto& rr : roles) {
            if (rr.pu) rr.pu->SetUnitLayouts(layouts);
        }
    }
    // Step every node in turn until all have stopped; a protocol that stalls fails, not hangs.
    for (size_t idle = 0, round = 0;; ++round) {
        bool did = false, all = true;
        for (auto& rr : roles) {
            did |= rr.node->Step();
            all &= rr.node->Stopped();
        }
        if (all) break;
        idle = did ? 0 : idle + 1;
        if (idle > 1000 || round > 50'000'000) {
            ADD_FAILURE() << "the protocol stalled; the host waits for: " << roles[0].node->WaitingFor();
            break;
        }
    }
    for (auto& rr : roles) {
        if (rr.cachedPu) d.stats += rr.cachedPu->Stats();
        if (rr.pu) {
            d.stats += rr.pu->Stats();
            d.requests += rr.pu->Counters().requests;
            d.cacheHits += rr.pu->Counters().cacheHits;
            d.boxRequests += rr.pu->Counters().boxRequests;
            d.evictions += rr.pu->Counters().cacheEvictions;
            d.treeJobs += rr.pu->Counters().treeJobs;
            d.treeShares += rr.pu->Counters().treeShares;
        }
        if (rr.au) d.served += rr.au->Counters().store.requests;
    }
    d.raysReported = roles[0].host->RaysReported();
    d.received = roles[0].host->Received();
    for (auto& r : routers) d.routers.push_back(r->Stats());
    return d;
}

void ExpectSame(const SingleRender& s, const Distributed& d) {
    const size_t n = s.buffers.ids.size();
    ASSERT_EQ(d.buffers.ids.size(), n);
    EXPECT_EQ(d.received, n);
    size_t bad = 0;
    for (size_t k = 0; k < n; ++k) {
        const bool same = s.buffers.ids[k] == d.buffers.ids[k] &&
                          std::memcmp(&s.buffers.t[k], &d.buffers.t[k], sizeof(float)) == 0 &&
                          std::memcmp(&s.buffers.cosine[k], &d.buffers.cosine[k], sizeof(float)) == 0 &&
                          std::memcmp(&s.buffers.color[k], &d.buffers.color[k], sizeof(Vec3)) == 0;
        if (!same && bad++ < 3) {
            ADD_FAILURE() << "grid point " << k << ": id " << s.buffers.ids[k] << " vs " << d.buffers.ids[k]
                          << ", colour " << s.buffers.color[k].x << " vs " << d.buffers.color[k].x;
        }
    }
    EXPECT_EQ(bad, 0u);
    // The ray counts of interface.md's "rays" section.
    ExpectSameRayCounts(d.stats, s.stats);
    EXPECT_EQ(d.raysReported, s.stats.Total().rays);
    // Every request sent was served once, and the AUs did take part (the request scheme), or
    // none was made (cached).
    EXPECT_EQ(d.requests, d.served);
    if (d.scheme == Scheme::kRequests) {
        EXPECT_GT(d.served, 0u);
    } else {
        EXPECT_EQ(d.served, 0u);
    }
}

Scene LoadVendored(const std::string& name, Options& o) {
    o.scene.scenePath = std::string(SET_SOURCE_DIR) + "/tests/data/" + name;
    return PrepareScene(o.scene).scene;
}

struct Case {
    std::string name;
    int np;
    void (*set)(Options&);
};

const Case kCases[] = {
    // The cached scheme (the default): bands traced with the bricks sent at the set-up.
    {"cached np2 merged", 2, [](Options& o) { o.dist.roles = Roles::kMerged; }},
    {"cached np4 split", 4, [](Options&) {}},
    {"cached np8 split round-robin", 8,
     [](Options& o) { o.dist.aus = 2; o.dist.schedule = Schedule::kRoundRobin; }},
    {"cached np8 merged full", 8,
     [](Options& o) { o.dist.roles = Roles::kMerged; o.dist.topology = Topology::kFull; }},
    // The request scheme.
    {"np2 merged", 2, [](Options& o) { o.dist.scheme = Scheme::kRequests; o.dist.roles = Roles::kMerged; }},
    {"np4 split", 4, [](Options& o) { o.dist.scheme = Scheme::kRequests; }},
    {"np8 split interleaved k3", 8,
     [](Options& o) { o.dist.scheme = Scheme::kRequests; o.dist.aus = 3; o.dist.storage = StorageScheme::kInterleaved; o.dist.k = 3; }},
    {"np8 merged round-robin batch 1", 8,
     [](Options& o) { o.dist.scheme = Scheme::kRequests; o.dist.roles = Roles::kMerged; o.dist.schedule = Schedule::kRoundRobin; o.dist.batch = 1; }},
    {"np8 split controller rank, 1 ray in flight", 8,
     [](Options& o) { o.dist.scheme = Scheme::kRequests; o.dist.controller = Controller::kRank; o.dist.inFlight = 1; }},
    {"np8 split cache 64", 8, [](Options& o) { o.dist.scheme = Scheme::kRequests; o.dist.aus = 3; o.dist.cacheCells = 64; }},
    {"np4 merged cache 100000 interleaved", 4,
     [](Options& o) { o.dist.scheme = Scheme::kRequests; o.dist.roles = Roles::kMerged; o.dist.cacheCells = 100000; o.dist.storage = StorageScheme::kInterleaved; }},
    // --node-memory's fallback: a box cache bounded in bytes, small enough to evict.
    {"np8 split au 3, cache of 2 KB", 8,
     [](Options& o) { o.dist.scheme = Scheme::kRequests; o.dist.aus = 3; o.dist.cacheBytes = 2 << 10; }},
    // --intersect-tree (8.6): long windows tested in shares by a subcube of PUs, the hit
    // reduced along its links. L 0 shares every window with candidates; split np 8 gives PUs
    // 2, 3 a group of 2 and PUs 4-7 one of 4; one cell a slice makes the lists long.
    {"np8 merged intersect-tree 8,0", 8,
     [](Options& o) { o.dist.scheme = Scheme::kRequests; o.dist.roles = Roles::kMerged; o.dist.intersectTree = 8; o.dist.intersectTreeMin = 0; }},
    {"np8 split intersect-tree 4,1, one cell a slice", 8,
     [](Options& o) {
         o.dist.scheme = Scheme::kRequests; o.dist.intersectTree = 4; o.dist.intersectTreeMin = 1;
         o.accel.set.sizing = CellSizing::kCount; o.accel.set.cellsU = o.accel.set.cellsV = 1;
     }},
    {"np16 split au 2 intersect-tree 16,0 interleaved, 1 ray in flight", 16,
     [](Options& o) {
         o.dist.scheme = Scheme::kRequests; o.dist.aus = 2; o.dist.storage = StorageScheme::kInterleaved;
         o.dist.intersectTree = 16; o.dist.intersectTreeMin = 0; o.dist.inFlight = 1;
     }},
    {"np16 split au 3 interleaved k2 controller host full", 16,
     [](Options& o) {
         o.dist.scheme = Scheme::kRequests;
         o.dist.aus = 4; o.dist.storage = StorageScheme::kInterleaved; o.dist.k = 2;
         o.dist.controller = Controller::kHost; o.dist.topology = Topology::kFull;
     }},
};

TEST(Node, DistributedEqualsSingleProcess) {
    for (const char* sceneName : {"mount_1.nff", "gears_1.nff", "balls_1.nff"}) {
        Options base;
        base.scene.spd = true;
        base.quiet = true;
        const Scene scene = LoadVendored(sceneName, base);
        // A small corner grid: the SPD procedure's conventions at 24 x 24.
        Scene small = scene;
        small.camera.width = small.camera.height = 24;
        const SingleRender single = RenderSingle(small, base.accel, base.render, base.scene.spd);
        for (const Case& c : kCases) {
            SCOPED_TRACE(std::string(sceneName) + ": " + c.name);
            Options o = base;
            c.set(o);
            const Distributed d = RenderDistributed(small, o, c.np);
            ExpectSame(single, d);
            if (o.dist.cacheCells > 0 || o.dist.cacheBytes > 0) {
                // The cache is used: boxes were asked for, and some found again.
                EXPECT_GT(d.boxRequests, 0u);
                EXPECT_GT(d.cacheHits, 0u);
            }
            if (o.dist.intersectTree > 1) {
                // Windows were handed out, and other PUs tested shares of them.
                EXPECT_GT(d.treeJobs, 0u);
                EXPECT_GT(d.treeShares, 0u);
            }
            if (o.dist.cacheBytes > 0 && std::string(sceneName) != "balls_1.nff") {
                EXPECT_GT(d.evictions, 0u);  // full, so it evicted (and the image is the same)
            }
            if (::testing::Test::HasFailure()) return;
        }
    }
}

TEST(Node, HypercubeCarriesMessagesBetweenNeighboursOnly) {
    Options o;
    o.scene.spd = true;
    o.quiet = true;
    Scene scene = LoadVendored("tetra_1.nff", o);
    scene.camera.width = scene.camera.height = 16;
    const Distributed d = RenderDistributed(scene, o, 8);
    uint64_t multiHop = 0;
    for (int r = 0; r < 8; ++r) {
        const RouterStats& s = d.routers[size_t(r)];
        for (int to = 0; to < 8; ++to) {
            if (s.toRank[size_t(to)].messages > 0) {
                EXPECT_EQ(Distance(r, to), 1) << r << " -> " << to;
            }
        }
        for (size_t h = 2; h < s.hopHistogram.size(); ++h) multiHop += s.hopHistogram[h];
    }
    EXPECT_GT(multiHop, 0u);  // some traffic crossed the cube (PU 3 -> host 0 is two hops)
    // With the emulation off, messages go straight to their rank.
    o.dist.topology = Topology::kFull;
    const Distributed f = RenderDistributed(scene, o, 8);
    for (const RouterStats& s : f.routers) EXPECT_EQ(s.forwards, 0u);
}

TEST(RankLayout, PuSubcubesHoldPusOnly) {
    DistributedOptions o;
    const RankLayout split = RankLayout::Make(8, o);  // 0 host, 1 AU, 2-7 PUs
    EXPECT_EQ(split.PuSubcubeBits(2, 3), 1);  // {2, 3}; {0..3} holds the host
    EXPECT_EQ(split.PuSubcubeBits(5, 3), 2);  // {4..7}
    EXPECT_EQ(split.PuSubcubeBits(5, 1), 1);  // no more than asked for
    EXPECT_EQ(split.PuSubcubeBits(1, 3), 0);  // the AU
    o.roles = Roles::kMerged;
    EXPECT_EQ(RankLayout::Make(8, o).PuSubcubeBits(3, 5), 3);  // every rank a PU, no more than 8
}

TEST(RankLayout, RefusesWhatCannotWork) {
    DistributedOptions o;
    EXPECT_THROW(RankLayout::Make(6, o), UsageError);  // not a power of two
    EXPECT_THROW(RankLayout::Make(2, o), UsageError);  // split needs host, PU, AU
    o.aus = 3;
    EXPECT_THROW(RankLayout::Make(4, o), UsageError);  // no PU left
    o.aus = 2;
    const RankLayout l = RankLayout::Make(4, o);
    EXPECT_EQ(l.aus.size(), 2u);
    EXPECT_EQ(l.pus.size(), 1u);
    o = DistributedOptions{};
    o.roles = Roles::kMerged;
    EXPECT_EQ(RankLayout::Make(2, o).pus.size(), 2u);
    o.controller = Controller::kRank;
    EXPECT_THROW(RankLayout::Make(8, o), UsageError);
}

}  // namespace
}  // namespace setmpi

namespace setmpi {
namespace {

// The host's end-of-run bookkeeping: a start ray that comes back twice, or one never handed
// out, is an error, not a silent overwrite.
// A host (rank 0) of a 4-rank layout over a w x h grid, and PU 3 talking to it.
struct HostAndPu {
    testutil::InProcNetwork net{4};
    testutil::InProcTransport t0{net, 0}, t3{net, 3};
    Router host{t0, Topology::kFull}, pu{t3, Topology::kFull};
    RankLayout layout;
    FrameBuffers buffers;
    std::unique_ptr<HostRole> role;
    HostAndPu(const Options& o, int w, int h) : layout(RankLayout::Make(4, o.dist)) {
        buffers.Resize(w, h, o.render.aovCost);
        role = std::make_unique<HostRole>(host, layout, RoleSettingsOf(o), buffers, nullptr);
    }
    // PU 3 asks for up to `n` start rays; the range the host gave (count 0 if none).
    WorkRange AskForWork(uint32_t n) {
        std::vector<char> m;
        pu.Send(0, kMsgWorkRequest, n, 0, nullptr, 0);
        if (!host.Receive(m)) return WorkRange{};
        role->OnWorkRequest(m);
        if (!pu.Receive(m)) return WorkRange{};
        return ItemsOf<WorkRange>(m)[0];
    }
};

TEST(HostRole, RefusesDuplicatedAndUnknownResults) {
    Options o;
    o.dist.scheme = Scheme::kRequests;  // dealt point by point (cached: by bands)
    HostAndPu hp(o, 4, 4);
    Router& host = hp.host;
    Router& pu = hp.pu;
    HostRole& role = *hp.role;
    const WorkRange got = hp.AskForWork(8);
    ASSERT_GT(got.count, 0u);
    std::vector<char> m;
    PointResult r;
    r.k = got.first;
    pu.Send(0, kMsgResults, 0, 1, &r, sizeof r);
    ASSERT_TRUE(host.Receive(m));
    role.OnResults(m);
    EXPECT_EQ(role.Received(), 1u);
    EXPECT_THROW(role.OnResults(m), RuntimeFailure);  // the same start ray again
    r.k = 15;                                           // never handed out
    pu.Send(0, kMsgResults, 0, 1, &r, sizeof r);
    ASSERT_TRUE(host.Receive(m));
    EXPECT_THROW(role.OnResults(m), RuntimeFailure);
}

// The cached scheme's band results: each field lands on its own grid point, and a band that
// comes back twice, one never handed out or one whose size does not match its count is an
// error.
TEST(HostRole, TakesBandResultsFieldByField) {
    HostAndPu hp(Options{}, 4, 8);  // the cached scheme: dealt by bands of four rows
    Router& host = hp.host;
    Router& pu = hp.pu;
    HostRole& role = *hp.role;
    const FrameBuffers& buffers = hp.buffers;
    const WorkRange got = hp.AskForWork(16);
    ASSERT_GE(got.count, 6u);
    std::vector<char> m;
    // Points first + 2 .. first + 5, each field telling its point apart.
    const uint32_t n = 4, first = got.first + 2;
    std::vector<char> tail(n * BandPointBytes(false));
    char* at = tail.data();
    auto put = [&](auto value) {
        std::memcpy(at, &value, sizeof value);
        at += sizeof value;
    };
    for (uint32_t i = 0; i < n; ++i) put(int32_t(100 + i));       // ids
    for (uint32_t i = 0; i < n; ++i) put(1.5f + float(i));        // t
    for (uint32_t i = 0; i < n; ++i) put(0.25f * float(i));       // cosine
    for (uint32_t i = 0; i < 3 * n; ++i) put(10.0f + float(i));   // colour, x y z a point
    BandResults head{first, 77, 0, 0};
    pu.Send(0, kMsgBandResults, 0, n, &head, sizeof head, tail.data(), tail.size());
    ASSERT_TRUE(host.Receive(m));
    role.OnBandResults(m);
    EXPECT_EQ(role.Received(), n);
    EXPECT_EQ(role.RaysReported(), 77u);
    for (uint32_t i = 0; i < n; ++i) {
        EXPECT_EQ(buffers.ids[first + i], int32_t(100 + i));
        EXPECT_EQ(buffers.t[first + i], 1.5f + float(i));
        EXPECT_EQ(buffers.cosine[first + i], 0.25f * float(i));
        EXPECT_EQ(buffers.color[first + i], Vec3(10.0f + 3 * i, 11.0f + 3 * i, 12.0f + 3 * i));
    }
    EXPECT_EQ(buffers.ids[first - 1], buffers.ids[first + n + 1]);  // the others untouched
    EXPECT_THROW(role.OnBandResults(m), RuntimeFailure);  // the same points again
    head.first = got.first + got.count;                    // never handed out
    pu.Send(0, kMsgBandResults, 0, n, &head, sizeof head, tail.data(), tail.size());
    ASSERT_TRUE(host.Receive(m));
    EXPECT_THROW(role.OnBandResults(m), RuntimeFailure);
    head.first = got.first;  // one point's bytes short
    pu.Send(0, kMsgBandResults, 0, n, &head, sizeof head, tail.data(), tail.size() - BandPointBytes(false));
    ASSERT_TRUE(host.Receive(m));
    EXPECT_THROW(role.OnBandResults(m), RuntimeFailure);
    // The cost channels, whole, for the two points not sent yet, to a run without --aov cost
    // (whose buffers have no room for them).
    BandResults withCost{got.first, 0, 1, 0};
    std::vector<char> costTail(2 * BandPointBytes(true));
    pu.Send(0, kMsgBandResults, 0, 2, &withCost, sizeof withCost, costTail.data(), costTail.size());
    ASSERT_TRUE(host.Receive(m));
    EXPECT_THROW(role.OnBandResults(m), RuntimeFailure);
    EXPECT_EQ(role.Received(), n);
}

// Band results as runs of equal points (a mostly empty image): PackBandPoints sends runs only
// where they are smaller, the host spreads each run over its points, and runs that do not
// cover the band's points are an error.
TEST(HostRole, TakesBandResultsAsRuns) {
    HostAndPu hp(Options{}, 4, 8);
    Router& host = hp.host;
    Router& pu = hp.pu;
    HostRole& role = *hp.role;
    const WorkRange got = hp.AskForWork(16);
    ASSERT_GE(got.count, 8u);
    // Points 0-5 alike, 6 another, 7 like 0-5 again: three runs. No field is what the host's
    // buffers start with, so every point must come from its run.
    FrameBuffers b;
    b.Resize(4, 8, true);
    const uint32_t n = 8;
    for (uint32_t i = 0; i < n; ++i) {
        b.ids[i] = i == 6 ? 42 : 7;
        b.t[i] = i == 6 ? 2.5f : 9.0f;
        b.cosine[i] = i == 6 ? 0.5f : 0.75f;
        b.color[i] = i == 6 ? Vec3(1, 2, 3) : Vec3(0.1f, 0.2f, 0.3f);
    }
    BandResults head{got.first, 9, 0, 0};
    std::vector<char> tail;
    PackBandPoints(b, 0, n, false, head, tail);
    EXPECT_EQ(head.runs, 3u);
    EXPECT_EQ(tail.size(), 3 * BandRunBytes(false));
    pu.Send(0, kMsgBandResults, 0, n, &head, sizeof head, tail.data(), tail.size());
    std::vector<char> m;
    ASSERT_TRUE(host.Receive(m));
    role.OnBandResults(m);
    EXPECT_EQ(role.Received(), n);
    for (uint32_t i = 0; i < n; ++i) {
        const size_t k = got.first + i;
        EXPECT_EQ(hp.buffers.ids[k], b.ids[i]) << i;
        EXPECT_EQ(hp.buffers.t[k], b.t[i]) << i;
        EXPECT_EQ(hp.buffers.cosine[k], b.cosine[i]) << i;
        EXPECT_EQ(hp.buffers.color[k], b.color[i]) << i;
    }
    // Every point different: the field arrays are smaller, and they are what goes.
    for (uint32_t i = 0; i < n; ++i) b.ids[i] = int32_t(i);
    PackBandPoints(b, 0, n, false, head, tail);
    EXPECT_EQ(head.runs, 0u);
    EXPECT_EQ(tail.size(), n * BandPointBytes(false));
    // Runs of 7 points for a band of 8 are refused.
    for (uint32_t i = 0; i < n; ++i) {
        b.ids[i] = -1;
        b.t[i] = kInf;
        b.cosine[i] = 0.0f;
        b.color[i] = Vec3(0.1f, 0.2f, 0.3f);
    }
    head = BandResults{got.first + n, 0, 0, 0};
    PackBandPoints(b, 0, n - 1, false, head, tail);
    ASSERT_EQ(head.runs, 1u);
    pu.Send(0, kMsgBandResults, 0, n, &head, sizeof head, tail.data(), tail.size());
    ASSERT_TRUE(host.Receive(m));
    EXPECT_THROW(role.OnBandResults(m), RuntimeFailure);
}

}  // namespace
}  // namespace setmpi
