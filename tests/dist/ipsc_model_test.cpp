// The iPSC cost model: exact increments, the max over ranks, projection against prediction,
// the published figures against the relations their sources state, and the errors.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <stdexcept>

#include "dist/ipsc_model.h"

namespace setmpi {
namespace {

const char* const kPublished[] = {"ipsc1", "ipsc2", "ipsc860"};

RankWork Work(int rank, const std::string& role, uint64_t messages, uint64_t bytes,
              uint64_t tests) {
    RankWork w;
    w.rank = rank;
    w.role = role;
    w.messagesSent = messages;
    w.bytesSent = bytes;
    w.tests = tests;
    w.steps = 3 * tests;
    w.raysShaded = tests / 10;
    w.requestsServed = tests / 20;
    return w;
}

void ExpectRelNear(double actual, double expected) {
    EXPECT_NEAR(actual, expected, 1e-12 * std::abs(expected)) << "expected " << expected;
}

TEST(IpscModel, DoublingMessagesAddsExactlyMessagesTimesStartup) {
    for (const char* name : kPublished) {
        const MachineModel m = IpscModel(name);
        RankWork w = Work(0, "PU", 1000, 0, 5000);
        const double before = PredictRunTime({w}, m).seconds;
        w.messagesSent *= 2;
        ExpectRelNear(PredictRunTime({w}, m).seconds - before, 1000 * m.messageStartupS);
    }
}

TEST(IpscModel, PredictionIsTheBusiestRank) {
    const MachineModel m = IpscModel("ipsc2");
    const std::vector<RankWork> ranks = {Work(0, "host", 50, 5000, 0),
                                         Work(1, "PU", 200, 20000, 90000),
                                         Work(2, "AU", 900, 9000, 100)};
    const Prediction p = PredictRunTime(ranks, m);
    ASSERT_EQ(p.perRankSeconds.size(), 3u);
    // Rank 1 by hand: 200 starts, 20000 bytes, 90000 tests, 270000 steps, 9000 shades, 4500
    // serves; the others are far lighter.
    const double rank1 = 200 * m.messageStartupS + 20000 * m.perByteS + 90000 * m.testS +
                         270000 * m.stepS + 9000 * m.shadeS + 4500 * m.serveS;
    ExpectRelNear(p.perRankSeconds[1], rank1);
    EXPECT_LT(p.perRankSeconds[0], rank1);
    EXPECT_LT(p.perRankSeconds[2], rank1);
    EXPECT_EQ(p.seconds, p.perRankSeconds[1]);
}

// Eight node ranks; an AU sends twice a PU's own messages. Every node forwards 5/7 of the
// mean own messages (the 12/7 mean hops of a 3-cube), as uniform e-cube traffic spreads them.
std::vector<RankWork> EvenRun(const std::vector<std::string>& roles) {
    const auto own = [](const std::string& role) -> uint64_t { return role == "AU" ? 1400 : 700; };
    uint64_t ownTotal = 0;
    for (const std::string& r : roles) ownTotal += own(r);
    const uint64_t forwards = ownTotal / roles.size() * 5 / 7;
    std::vector<RankWork> ranks = {Work(0, "host", 40, 4000, 0)};
    for (size_t i = 0; i < roles.size(); ++i) {
        const bool au = roles[i] == "AU";
        RankWork w = Work(int(i) + 1, roles[i], own(roles[i]) + forwards,
                          100 * (own(roles[i]) + forwards), au ? 0 : 70000);
        w.forwards = forwards;
        w.bytesForwarded = 100 * forwards;
        if (au) w.requestsServed = 30000;
        ranks.push_back(w);
    }
    return ranks;
}

TEST(IpscModel, ProjectionAtTheMeasuredSizeReproducesAnEvenRun) {
    const std::vector<std::vector<std::string>> layouts = {
        std::vector<std::string>(8, "PU+AU"), {"PU", "AU", "PU", "AU", "PU", "AU", "PU", "AU"}};
    for (const auto& layout : layouts) {
        const std::vector<RankWork> ranks = EvenRun(layout);
        for (const char* name : kPublished) {
            const MachineModel m = IpscModel(name);
            const Prediction measured = PredictRunTime(ranks, m);
            const Prediction projected = ProjectToCube(ranks, m, 3);
            ExpectRelNear(projected.seconds, measured.seconds);
            ExpectRelNear(projected.perRankSeconds[0], measured.perRankSeconds[0]);  // host
            ExpectRelNear(projected.perRankSeconds[1], measured.perRankSeconds[1]);
            ExpectRelNear(projected.perRankSeconds.back(), measured.perRankSeconds.back());
        }
    }
}

TEST(IpscModel, ProjectionSpreadsWorkAndAddsTheHopsOfTheLargerCube) {
    const std::vector<RankWork> ranks = EvenRun(std::vector<std::string>(8, "PU+AU"));
    // Compute only: 16 nodes share the work of 8.
    MachineModel compute;
    compute.testS = 1e-6;
    ExpectRelNear(ProjectToCube(ranks, compute, 4).seconds, 70000 * 1e-6 / 2);
    // Hops only: 8 x 700 own messages over 16 nodes, each with 32/15 - 1 extra hops.
    MachineModel hops;
    hops.perHopS = 1e-4;
    ExpectRelNear(ProjectToCube(ranks, hops, 4).seconds, 8 * 700 * (32.0 / 15 - 1) / 16 * 1e-4);
    // A 2-node cube has no forwards at all.
    EXPECT_EQ(ProjectToCube(ranks, hops, 1).seconds, 0.0);
}

TEST(IpscModel, MeanCubeDistanceMatchesCountingEveryPair) {
    for (int d = 1; d <= 7; ++d) {
        const unsigned n = 1u << d;
        double hops = 0;
        for (unsigned a = 0; a < n; ++a)
            for (unsigned b = 0; b < n; ++b) hops += std::popcount(a ^ b);
        ExpectRelNear(MeanCubeDistance(d), hops / (double(n) * (n - 1)));
    }
}

TEST(IpscModel, UnknownNamesThrowNamingTheKnownOnes) {
    for (const std::string bad : {"ipsc3", "", "IPSC2", "here"}) {
        try {
            IpscModel(bad);
            ADD_FAILURE() << "'" << bad << "' did not throw";
        } catch (const std::invalid_argument& e) {
            const std::string what = e.what();
            for (const char* name : kPublished)
                EXPECT_NE(what.find(name), std::string::npos) << what;
        }
    }
    for (const char* name : kPublished) EXPECT_EQ(IpscModel(name).name, name);
}

TEST(IpscModel, CalibratedModelFedKnownCostsReturnsTheKnownTotal) {
    // 2 us a test, 0.5 us a step, 7 us a shade, 3 us a serve, 40 us a message, 10 ns a byte,
    // 25 us a forward (and 10 ns a forwarded byte, the emulation re-sending it).
    const MachineModel here = CalibratedModel(2e-6, 0.5e-6, 7e-6, 3e-6, 40e-6, 10e-9, 25e-6);
    EXPECT_EQ(here.name, "here");
    RankWork w;
    w.tests = 1000000;        // 2 s
    w.steps = 4000000;        // 2 s
    w.raysShaded = 100000;    // 0.7 s
    w.requestsServed = 5000;  // 0.015 s
    w.messagesSent = 30000;   // 20000 own: 0.8 s
    w.forwards = 10000;       // 0.25 s
    w.bytesSent = 3000000;    // 2000000 own and 1000000 forwarded: 0.03 s
    w.bytesForwarded = 1000000;
    ExpectRelNear(PredictRunTime({w}, here).seconds, 2 + 2 + 0.7 + 0.015 + 0.8 + 0.25 + 0.03);
    // With a cost per start ray (1.5 us), the trees a PU traced add exactly theirs.
    const MachineModel withTrees =
        CalibratedModel(2e-6, 0.5e-6, 7e-6, 3e-6, 40e-6, 10e-9, 25e-6, 0, 1.5e-6);
    w.trees = 200000;  // 0.3 s
    ExpectRelNear(PredictRunTime({w}, withTrees).seconds,
                  2 + 2 + 0.7 + 0.015 + 0.8 + 0.25 + 0.03 + 0.3);
    // A projection spreads the trees too: the host apart, one PU's trees over the 4 nodes of
    // a 2-cube.
    std::vector<RankWork> two = {w, w};
    two[0].rank = 0, two[0].role = "host", two[1].rank = 1, two[1].role = "PU";
    two[0].trees = 0;
    MachineModel treesOnly;
    treesOnly.treeS = 1e-6;
    ExpectRelNear(ProjectToCube(two, treesOnly, 2).seconds, 200000 * 1e-6 / 4);
}

TEST(IpscModel, PublishedFiguresKeepTheRelationsTheirSourcesState) {
    const MachineModel m1 = IpscModel("ipsc1"), m2 = IpscModel("ipsc2"),
                       m860 = IpscModel("ipsc860");
    // Arlauskas 1988: 3 times the iPSC/1's neighbour latency, up to 20 times its multi-hop.
    ExpectRelNear(m1.messageStartupS / m2.messageStartupS, 3.0);
    const double ratio7 = (m1.messageStartupS + 6 * m1.perHopS) /
                          (m2.messageStartupS + 6 * m2.perHopS);
    EXPECT_GT(ratio7, 15);
    EXPECT_LT(ratio7, 25);
    ExpectRelNear(m1.perByteS / m2.perByteS, 10.0 / 2);  // a tenth of the full-duplex rate
    // Each generation computes faster; every figure has a source.
    EXPECT_GT(m1.testS, m2.testS);
    EXPECT_GT(m2.testS, m860.testS);
    for (const MachineModel& m : {m1, m2, m860}) EXPECT_FALSE(m.source.empty()) << m.name;
}

TEST(IpscModel, ImpossibleInputsThrow) {
    const MachineModel m = IpscModel("ipsc2");
    RankWork w = Work(3, "PU", 10, 100, 0);
    w.forwards = 11;
    EXPECT_THROW(PredictRunTime({w}, m), std::invalid_argument);
    const std::vector<RankWork> even = EvenRun(std::vector<std::string>(8, "PU"));
    EXPECT_THROW(ProjectToCube(even, m, 0), std::invalid_argument);
    EXPECT_THROW(ProjectToCube(even, m, 8), std::invalid_argument);
    EXPECT_THROW(ProjectToCube({Work(0, "host", 1, 1, 1)}, m, 3), std::invalid_argument);
    EXPECT_THROW(MeanCubeDistance(0), std::invalid_argument);
}

}  // namespace
}  // namespace setmpi

namespace setmpi {
namespace {

// Ranks sharing fewer cores than there are ranks: the run takes at least all their work over
// the cores; with a core per rank (0) only the busiest rank counts.
TEST(IpscModel, SharedCoresBoundTheRunByAllTheWork) {
    std::vector<RankWork> ranks(4);
    for (RankWork& w : ranks) w.tests = 1000;  // 1 ms each at 1 us a test
    const MachineModel perNode = CalibratedModel(1e-6, 0, 0, 0, 0, 0, 0);
    EXPECT_DOUBLE_EQ(PredictRunTime(ranks, perNode).seconds, 1e-3);
    const MachineModel twoCores = CalibratedModel(1e-6, 0, 0, 0, 0, 0, 0, 2);
    EXPECT_DOUBLE_EQ(PredictRunTime(ranks, twoCores).seconds, 2e-3);
    const MachineModel eightCores = CalibratedModel(1e-6, 0, 0, 0, 0, 0, 0, 8);
    EXPECT_DOUBLE_EQ(PredictRunTime(ranks, eightCores).seconds, 1e-3);
}

// Contention: with 8 ranks on 2 cores and exponent 0.5 every rank's work costs (8 / 2)^0.5 = 2
// times its counts' costs; without shared cores (the iPSC) the exponent does nothing; a
// projection to a cube gives every node a processor of its own, so no contention either.
TEST(IpscModel, ContentionScalesTheWorkByRanksPerCore) {
    std::vector<RankWork> ranks(8);
    for (RankWork& w : ranks) w.tests = 1000;  // 1 ms each at 1 us a test
    const MachineModel plain = CalibratedModel(1e-6, 0, 0, 0, 0, 0, 0, 2);
    const MachineModel contended = CalibratedModel(1e-6, 0, 0, 0, 0, 0, 0, 2, 0, 0.5);
    EXPECT_DOUBLE_EQ(PredictRunTime(ranks, plain).seconds, 4e-3);
    EXPECT_DOUBLE_EQ(PredictRunTime(ranks, contended).seconds, 8e-3);
    const MachineModel perNode = CalibratedModel(1e-6, 0, 0, 0, 0, 0, 0, 0, 0, 0.5);
    EXPECT_DOUBLE_EQ(PredictRunTime(ranks, perNode).seconds, 1e-3);

    std::vector<RankWork> two(2);
    two[0].role = "host";
    two[1].rank = 1, two[1].role = "PU", two[1].tests = 8000;  // 8 ms over 8 nodes: 1 ms each
    ExpectRelNear(ProjectToCube(two, contended, 3).seconds, ProjectToCube(two, plain, 3).seconds);
    ExpectRelNear(ProjectToCube(two, contended, 3).seconds, 1e-3);
}

}  // namespace
}  // namespace setmpi
