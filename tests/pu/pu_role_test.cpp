// The PU role (src/pu/pu_role.cpp) on its own: on an in-process hypercube
// (tests/support/inproc_transport.h) the test plays the host on rank 0 and the ranks' loop,
// AUs answer on ranks 1 and 2, and the PU on rank 3 asks for work, traces the start rays it is
// given, asks the AUs for object lists and sends back one result per start ray (through rank
// 1, which forwards). The results must equal the single-process renderer's with SET, and the
// PU's counters must count what it did.
#include "pu/pu_role.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "common/factory/accel_factory.h"
#include "common/render/render.h"
#include "common/scene/setup.h"
#include "au/au_role.h"
#include "au/au_store.h"
#include "app/options.h"
#include "app/settings.h"
#include "host/set_distribution.h"
#include "support/inproc_transport.h"
#include "support/single_render.h"

namespace setmpi {
namespace {

constexpr int kHost = 0, kPu = 3, kRanks = 4;

struct PuRun {
    std::vector<PointResult> results;  // by start ray
    std::vector<uint8_t> seen;
    RenderStats stats;
    PuCounters counters;
    uint64_t served = 0;               // requests the AUs answered
    uint64_t workMessages = 0;
};

Options TestOptions() {
    Options o;
    o.scene.spd = true;
    o.quiet = true;
    o.dist.scheme = Scheme::kRequests;
    o.dist.roles = Roles::kSplit;
    o.dist.aus = 2;  // four ranks: 0 host, AUs 1 and 2, the PU 3
    o.scene.scenePath = std::string(SET_SOURCE_DIR) + "/tests/data/balls_1.nff";
    return o;
}

// The AUs and the PU, made from the distribution as the program makes them, each rank's
// messages handed to its role here (the test is the ranks' loop).
struct Rank {
    std::unique_ptr<AuStore> store;
    std::unique_ptr<AuRole> au;
    std::unique_ptr<PuSetView> view;
    std::unique_ptr<PuRole> pu;
    bool stopped = false;
};

Rank MakeAu(Router& router, const RankLayout& layout, const Options& o, SetDistribution& parts) {
    Rank r;
    const int unit = layout.auIndex[size_t(router.Rank())];
    const BrickSizing sizing =
        o.accel.set.brickGrid == BrickGrid::kFine ? kBrickSizingFine : kBrickSizingCoarse;
    r.store = std::make_unique<AuStore>(std::move(parts.facesPerAu[size_t(unit)]), parts.box,
                                        parts.scale, sizing);
    r.au = std::make_unique<AuRole>(router, *r.store);
    return r;
}

Rank MakePu(Router& router, const RankLayout& layout, const Options& o, const Scene& scene,
            const FrameSpec& frame, const SetDistribution& parts) {
    Rank r;
    r.view = std::make_unique<PuSetView>(scene, parts.box, parts.scale, parts.positions,
                                         parts.pieces, parts.extents, o.accel.set.marking, parts.storage);
    r.view->firstWindow = o.dist.firstWindow;
    r.view->unitBoxes = parts.unitBoxes;
    r.pu = std::make_unique<PuRole>(router, layout, RoleSettingsOf(o), scene, frame, *r.view,
                                    nullptr);
    return r;
}

// Receives what came to the rank, hands it to its role, lets the role work.
bool StepRank(Router& router, Rank& r) {
    bool did = false;
    std::vector<char> m;
    while (router.Receive(m)) {
        did = true;
        const uint16_t type = HeaderOf(m).type;
        if (type == kMsgStop) {
            r.stopped = true;
        } else if (r.au && type == kMsgListRequest) {
            r.au->OnRequests(std::move(m));
        } else if (r.pu && type == kMsgWork) {
            r.pu->OnWork(m);
        } else if (r.pu && type == kMsgListReply) {
            r.pu->OnReply(m);
        } else {
            ADD_FAILURE() << "rank " << router.Rank() << " got a " << MsgTypeName(type);
        }
    }
    if (r.stopped) return did;
    if (r.au) did |= r.au->Serve();
    if (r.pu) did |= r.pu->Step();
    return did;
}

// The host's part, by hand: the first work request gets `first` start rays, later ones what
// is left in ranges of `chunk`, then an empty range; once every result is in, stop.
PuRun RunPu(const Scene& scene, const Options& o, uint32_t first, uint32_t chunk) {
    const FrameSpec frame = CameraFrame(scene, o.scene.spd);
    const uint32_t total = uint32_t(frame.GridWidth() * frame.GridHeight());
    const RankLayout layout = RankLayout::Make(kRanks, o.dist);
    EXPECT_EQ(layout.aus, (std::vector<int>{1, 2}));
    EXPECT_EQ(layout.pus, (std::vector<int>{kPu}));
    testutil::InProcNetwork net(kRanks);
    std::vector<std::unique_ptr<testutil::InProcTransport>> transports;
    std::vector<std::unique_ptr<Router>> routers;
    for (int r = 0; r < kRanks; ++r) {
        transports.push_back(std::make_unique<testutil::InProcTransport>(net, r));
        routers.push_back(std::make_unique<Router>(*transports.back(), o.dist.topology));
    }
    SetDistribution parts = DistributeSet(scene, o.accel.set, o.dist, int(layout.aus.size()));
    for (size_t unit = 0; unit < layout.aus.size(); ++unit) {
        parts.unitBoxes.push_back(CutUnitShare(parts, int(unit)));
    }
    std::vector<Rank> ranks(kRanks);
    for (int r : layout.aus) ranks[size_t(r)] = MakeAu(*routers[size_t(r)], layout, o, parts);
    ranks[kPu] = MakePu(*routers[kPu], layout, o, scene, frame, parts);
    Router& host = *routers[kHost];

    PuRun run;
    run.results.resize(total);
    run.seen.assign(total, 0);
    uint32_t next = 0, received = 0;
    bool stopped = false;
    auto allStopped = [&] {
        for (int r = 1; r < kRanks; ++r) {
            if (!ranks[size_t(r)].stopped) return false;
        }
        return true;
    };
    for (size_t idle = 0, round = 0; !allStopped(); ++round) {
        bool did = false;
        for (int r = 1; r < kRanks; ++r) did |= StepRank(*routers[size_t(r)], ranks[size_t(r)]);
        std::vector<char> m;
        while (host.Receive(m)) {
            did = true;
            const MsgHeader& h = HeaderOf(m);
            EXPECT_EQ(h.src, kPu);
            if (h.type == kMsgWorkRequest) {
                const uint32_t n = std::min(next == 0 ? first : chunk, total - next);
                const WorkRange r{next, n};
                next += n;
                host.Send(kPu, kMsgWork, 0, n ? 1 : 0, &r, n ? sizeof r : 0);
                ++run.workMessages;
            } else if (h.type == kMsgResults) {
                const PointResult* p = ItemsOf<PointResult>(m);
                for (uint32_t i = 0; i < h.count; ++i) {
                    EXPECT_LT(p[i].k, next) << "a start ray never handed out";
                    EXPECT_EQ(run.seen[p[i].k]++, 0) << "start ray " << p[i].k << " came back twice";
                    run.results[p[i].k] = p[i];
                }
                received += h.count;
            } else {
                ADD_FAILURE() << "the host got a " << MsgTypeName(h.type);
            }
        }
        if (received == total && !stopped) {
            for (int r = 1; r < kRanks; ++r) host.Send(r, kMsgStop, 0, 0, nullptr, 0);
            stopped = true;
        }
        idle = did ? 0 : idle + 1;
        if (idle > 1000 || round > 10'000'000) {
            ADD_FAILURE() << "the PU stalled with " << received << " of " << total << " results";
            break;
        }
    }
    run.stats = ranks[kPu].pu->Stats();
    run.counters = ranks[kPu].pu->Counters();
    for (int r : layout.aus) run.served += ranks[size_t(r)].au->Counters().store.requests;
    return run;
}

class PuRoleTest : public ::testing::Test {
protected:
    void SetUp() override {
        options_ = TestOptions();
        scene_ = PrepareScene(options_.scene).scene;
        scene_.camera.width = scene_.camera.height = 16;  // a small SPD corner grid
        single_ = RenderSingle(scene_, options_.accel, options_.render, options_.scene.spd);
    }
    Options options_;
    Scene scene_;
    SingleRender single_;
};

TEST_F(PuRoleTest, ResultsEqualTheSingleProcessRender) {
    const PuRun run = RunPu(scene_, options_, 40, 100);
    const size_t n = single_.buffers.ids.size();
    ASSERT_EQ(run.results.size(), n);
    size_t bad = 0;
    for (size_t k = 0; k < n; ++k) {
        const PointResult& r = run.results[k];
        const Vec3& c = single_.buffers.color[k];
        const bool same = run.seen[k] == 1 && r.primId == single_.buffers.ids[k] &&
                          std::memcmp(&r.t, &single_.buffers.t[k], sizeof(float)) == 0 &&
                          r.color[0] == c.x && r.color[1] == c.y && r.color[2] == c.z;
        if (!same && bad++ < 3) {
            ADD_FAILURE() << "start ray " << k << ": id " << r.primId << " vs "
                          << single_.buffers.ids[k];
        }
    }
    EXPECT_EQ(bad, 0u);
    // The PU's render counters are the single process's: the same rays of every kind.
    ExpectSameRayCounts(run.stats, single_.stats);
    uint64_t rays = 0;
    for (const PointResult& r : run.results) rays += r.rays;
    EXPECT_EQ(rays, single_.stats.Total().rays);  // what the host's end-of-run check adds up
}

TEST_F(PuRoleTest, CountsWhatItDid) {
    const PuRun run = RunPu(scene_, options_, 40, 100);
    const uint64_t n = single_.buffers.ids.size();
    EXPECT_EQ(run.counters.startRays, n);
    // Every request went to an AU (none on the PU's rank) and was served once.
    EXPECT_GT(run.counters.requests, 0u);
    EXPECT_EQ(run.counters.requests, run.served);
    EXPECT_EQ(run.counters.localRequests, 0u);
    EXPECT_GT(run.counters.requestMessages, 0u);
    EXPECT_LE(run.counters.requestMessages, run.counters.requests);  // packed per AU
    EXPECT_GT(run.counters.samples, 0u);
    EXPECT_GE(run.counters.windows, run.counters.startRays);  // every tree waited at least once
    EXPECT_EQ(run.counters.cacheHits + run.counters.cacheMisses, 0u);  // no --cache-cells
    // 40 + 100 + 100 + 16 start rays, then the empty range: five work messages.
    EXPECT_EQ(run.workMessages, (n - 40 + 99) / 100 + 2);
}

}  // namespace
}  // namespace setmpi
