#include "dist/ipsc_model.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace setmpi {
namespace {

// Floating-point operations per counted operation, counted on our own routines
// (geometry/primitives.cpp: sphere 36, watertight triangle 56, fewer for the misses that dominate);
// a divide or square root counts 4, a comparison 1. docs/ipsc-model.md shows the counts.
constexpr double kTestFlops = 40;
constexpr double kStepFlops = 10;
constexpr double kShadeFlops = 60;
constexpr double kServeFlops = 20;  // list lookup and packing, in flop-equivalents

MachineModel WithNodeRate(MachineModel m, double sustainedMflops) {
    const double secondsPerFlop = 1e-6 / sustainedMflops;
    m.testS = kTestFlops * secondsPerFlop;
    m.stepS = kStepFlops * secondsPerFlop;
    m.shadeS = kShadeFlops * secondsPerFlop;
    m.serveS = kServeFlops * secondsPerFlop;
    return m;
}

MachineModel Ipsc2() {
    MachineModel m;
    m.name = "ipsc2";
    m.messageStartupS = 350e-6;  // Arlauskas 1988: target zero-byte latency of the DCM
    m.perByteS = 1.0 / 2.8e6;    // 2.8 MB/s each direction
    m.perHopS = 10e-6;           // estimate: circuit switched, "nearly equal" at any distance
    m.perHopByteS = 0;           // the circuit streams the bytes through the routers
    m.source = "Arlauskas 1988 (C3P): 350 us, 2.8 MB/s; per hop estimated; "
               "node 0.1 MFLOPS (80386/80387 16 MHz, compiled C)";
    return WithNodeRate(m, 0.1);
}

// The iPSC/1 as Arlauskas 1988 states it relative to the iPSC/2: latency 3 times longer to a
// neighbour, full-duplex bandwidth a tenth, and store-and-forward in node software, so each
// hop costs a whole send again (which also gives his "up to twenty times" for multi-hop).
MachineModel Ipsc1() {
    MachineModel m;
    m.name = "ipsc1";
    m.messageStartupS = 3 * 350e-6;
    m.perByteS = 1.0 / (2 * 2.8e6 / 10);
    m.perHopS = m.messageStartupS;
    m.perHopByteS = m.perByteS;
    m.source = "derived from Arlauskas 1988 (x3 latency, 1/10 full-duplex bandwidth, "
               "store-and-forward); node 0.03 MFLOPS (80286/80287 8 MHz) estimated";
    return WithNodeRate(m, 0.03);
}

MachineModel Ipsc860() {
    MachineModel m;
    m.name = "ipsc860";
    m.messageStartupS = 75e-6;  // estimate, short messages; to check against Dunigan 1991
    m.perByteS = 1.0 / 2.5e6;   // ORNL: 20 Mbit/s between neighbours
    m.perHopS = 10e-6;          // estimate; Bokhari 1990: hops matter for short messages
    m.perHopByteS = 0;
    m.source = "ORNL CSEP (20 Mbit/s, 80 MFLOPS peak), Moyer 1991 (kernels ~1/10 of peak), "
               "Bokhari 1990; 75 us start-up and per hop estimated";
    return WithNodeRate(m, 8.0);
}

// The work of one node in fractional counts, so projected shares need no rounding.
struct Load {
    double ownMessages = 0, ownBytes = 0, forwards = 0, bytesForwarded = 0;
    double tests = 0, steps = 0, shaded = 0, served = 0, trees = 0;
};

Load LoadOf(const RankWork& w) {
    if (w.forwards > w.messagesSent || w.bytesForwarded > w.bytesSent)
        throw std::invalid_argument("rank " + std::to_string(w.rank) + " (" + w.role +
                                    ") forwarded more than it sent: " +
                                    std::to_string(w.forwards) + " of " +
                                    std::to_string(w.messagesSent) + " messages, " +
                                    std::to_string(w.bytesForwarded) + " of " +
                                    std::to_string(w.bytesSent) + " bytes");
    return {double(w.messagesSent - w.forwards), double(w.bytesSent - w.bytesForwarded),
            double(w.forwards), double(w.bytesForwarded), double(w.tests), double(w.steps),
            double(w.raysShaded), double(w.requestsServed), double(w.trees)};
}

// One rank's messages are serialised and it does not compute while it communicates.
double Seconds(const Load& l, const MachineModel& m) {
    return l.ownMessages * m.messageStartupS + l.ownBytes * m.perByteS +
           l.forwards * m.perHopS + l.bytesForwarded * m.perHopByteS + l.tests * m.testS +
           l.steps * m.stepS + l.shaded * m.shadeS + l.served * m.serveS + l.trees * m.treeS;
}

// The iPSC models reach d = 7 (128 nodes).
void CheckDimension(int dimension) {
    if (dimension < 1 || dimension > 7)
        throw std::invalid_argument("cube dimension must be 1..7 (2 to 128 nodes), not " +
                                    std::to_string(dimension));
}

// The prediction from per-rank seconds: each scaled by the contention of `ranks` ranks on the
// shared cores, then the busiest rank, and with shared cores at least all the work over them.
Prediction FromSeconds(std::vector<double> seconds, const MachineModel& model, double ranks) {
    const int sharedCores = model.sharedCores;
    if (sharedCores > 0 && model.contention != 0 && ranks > sharedCores) {
        const double factor = std::pow(ranks / double(sharedCores), model.contention);
        for (double& x : seconds) x *= factor;
    }
    Prediction p;
    p.seconds = seconds.empty() ? 0.0 : *std::max_element(seconds.begin(), seconds.end());
    if (sharedCores > 0) {
        double sum = 0;
        for (double x : seconds) sum += x;
        p.seconds = std::max(p.seconds, sum / double(sharedCores));
    }
    p.perRankSeconds = std::move(seconds);
    return p;
}

}  // namespace

MachineModel IpscModel(const std::string& name) {
    if (name == "ipsc1") return Ipsc1();
    if (name == "ipsc2") return Ipsc2();
    if (name == "ipsc860") return Ipsc860();
    const std::string known = "known models: ipsc1, ipsc2, ipsc860";
    if (name == "here")
        throw std::invalid_argument(
            "model 'here' is calibrated from measured costs (CalibratedModel); " + known);
    throw std::invalid_argument("unknown iPSC model '" + name + "'; " + known);
}

MachineModel CalibratedModel(double testS, double stepS, double shadeS, double serveS,
                             double messageS, double perByteS, double perHopS,
                             int sharedCores, double treeS, double contention) {
    MachineModel m;
    m.name = "here";
    m.sharedCores = sharedCores;
    m.messageStartupS = messageS;
    m.perByteS = perByteS;
    m.perHopS = perHopS;
    m.perHopByteS = perByteS;
    m.testS = testS;
    m.stepS = stepS;
    m.shadeS = shadeS;
    m.serveS = serveS;
    m.treeS = treeS;
    m.contention = contention;
    m.source = "calibrated on this machine";
    return m;
}

double MeanCubeDistance(int dimension) {
    CheckDimension(dimension);
    const double nodes = double(1u << dimension);
    return dimension * (nodes / 2) / (nodes - 1);
}

Prediction PredictRunTime(const std::vector<RankWork>& ranks, const MachineModel& model) {
    std::vector<double> seconds;
    for (const RankWork& w : ranks) seconds.push_back(Seconds(LoadOf(w), model));
    return FromSeconds(std::move(seconds), model, double(ranks.size()));
}

Prediction ProjectToCube(const std::vector<RankWork>& ranks, const MachineModel& model,
                         int dimension) {
    CheckDimension(dimension);
    std::vector<double> seconds;
    std::vector<std::string> roles;  // first-seen order
    std::map<std::string, Load> total;
    std::map<std::string, int> nRanks;
    int nNodeRanks = 0;
    for (const RankWork& w : ranks) {
        const Load l = LoadOf(w);
        if (w.role == "host") {
            seconds.push_back(Seconds(l, model));
            continue;
        }
        if (!nRanks.count(w.role)) roles.push_back(w.role);
        ++nRanks[w.role];
        ++nNodeRanks;
        Load& t = total[w.role];
        t.ownMessages += l.ownMessages;
        t.ownBytes += l.ownBytes;
        t.tests += l.tests;
        t.steps += l.steps;
        t.shaded += l.shaded;
        t.served += l.served;
        t.trees += l.trees;
    }
    if (nNodeRanks == 0)
        throw std::invalid_argument("no rank other than the host: no node work to spread");

    // A role keeps its share of the nodes, but never less than one node.
    const double nodes = double(1u << dimension);
    std::map<std::string, double> nodesOf;
    double allNodes = 0, ownMessages = 0, ownBytes = 0;
    for (const std::string& r : roles) {
        nodesOf[r] = std::max(1.0, nodes * nRanks[r] / nNodeRanks);
        allNodes += nodesOf[r];
        ownMessages += total[r].ownMessages;
        ownBytes += total[r].ownBytes;
    }
    // Uniform destinations under e-cube routing load every node with the same forwards.
    const double extraHops = MeanCubeDistance(dimension) - 1;
    for (const std::string& r : roles) {
        const Load& t = total[r];
        const double n = nodesOf[r];
        Load node;
        node.ownMessages = t.ownMessages / n;
        node.ownBytes = t.ownBytes / n;
        node.forwards = ownMessages * extraHops / allNodes;
        node.bytesForwarded = ownBytes * extraHops / allNodes;
        node.tests = t.tests / n;
        node.steps = t.steps / n;
        node.shaded = t.shaded / n;
        node.served = t.served / n;
        node.trees = t.trees / n;
        seconds.push_back(Seconds(node, model));
    }
    // A node of the paper cube has a processor of its own: no contention for it.
    return FromSeconds(std::move(seconds), model, model.sharedCores);
}

}  // namespace setmpi
