// The iPSC cost model: turns the per-rank counts of a distributed run into the run time the
// same work would take on an Intel hypercube (iPSC/1, iPSC/2, iPSC/860) or, calibrated, on
// this machine. Formulas, figures and their sources: docs/ipsc-model.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace setmpi {

// What one rank did in a run (measured by the MPI code).
struct RankWork {
    int rank = 0;
    std::string role;             // "host", "PU", "AU", "PU+AU", "host+PU+AU", ...
    uint64_t messagesSent = 0;    // point-to-point messages this rank sent (its own and forwards)
    uint64_t bytesSent = 0;       // their bytes (its own and forwards)
    uint64_t forwards = 0;        // messages it forwarded for others (e-cube routing hops)
    uint64_t bytesForwarded = 0;  // the bytes of those forwards (0 if not measured: see the doc)
    uint64_t tests = 0;           // ray-primitive intersection tests
    uint64_t steps = 0;           // boxes or slices visited, by the AU's and the PU's cached walks
    uint64_t raysShaded = 0;      // rays this rank traced: a hit shaded, a shadow ray answered
    uint64_t requestsServed = 0;  // object-list requests answered (AU)
    uint64_t trees = 0;           // start rays whose intensity tree this rank traced (PU)
    double busySeconds = 0, idleSeconds = 0;  // measured; not used by the prediction
};

// The cost of each counted operation on one machine, in seconds.
struct MachineModel {
    std::string name;             // "ipsc1", "ipsc2", "ipsc860", "here"
    double messageStartupS = 0;   // per message a rank sends of its own
    double perByteS = 0;          // per byte of its own messages
    double perHopS = 0;           // per forward: the extra hop of a non-neighbour message
    double perHopByteS = 0;       // per forwarded byte: store-and-forward re-sends it, a circuit not
    double testS = 0, stepS = 0, shadeS = 0, serveS = 0;  // node compute per operation
    // Per start ray a PU traces: beginning its tree, switching to it and back while it waits,
    // returning its result. Measured only "here" (0 for the iPSC models, whose published
    // figures have no such term).
    double treeS = 0;
    std::string source;           // where the figures come from (short citation)
    // Processors the ranks share (0: one per node, as on the iPSC). With fewer processors than
    // ranks, a run takes at least all the ranks' work divided over them.
    int sharedCores = 0;
    // Ranks sharing the cores also share their caches and are switched in and out by the
    // kernel, so each operation costs more the more ranks a core carries: with sharedCores,
    // every rank's work costs (ranks / sharedCores)^contention times its counts' costs
    // (fitted by scripts/check/model-check; 0 for the iPSC models, a processor per node).
    double contention = 0;
};

// The published machines "ipsc1", "ipsc2", "ipsc860". Throws std::invalid_argument for any
// other name, naming the known ones ("here" needs measurements: CalibratedModel).
MachineModel IpscModel(const std::string& name);

// The model "here", calibrated on this machine: seconds per test, step, traced ray and served
// request, per message, per byte and per forward, per start ray, and the contention exponent.
// The MPI emulation forwards in software, so a forwarded byte costs what a sent byte costs.
MachineModel CalibratedModel(double testS, double stepS, double shadeS, double serveS,
                             double messageS, double perByteS, double perHopS,
                             int sharedCores = 0, double treeS = 0, double contention = 0);

struct Prediction {
    std::vector<double> perRankSeconds;
    double seconds = 0;  // the busiest rank's prediction: ranks work in parallel
};

// One entry per rank, in input order. Throws std::invalid_argument if a rank forwarded more
// messages or bytes than it sent.
Prediction PredictRunTime(const std::vector<RankWork>& ranks, const MachineModel& model);

// The run's work on a cube of 2^dimension nodes (dimension 1..7): ranks with role "host" stay
// as measured (the cube manager is outside the cube); every other role keeps its share of the
// nodes and its total work and own messages, spread evenly over its nodes; each own message
// travels the mean e-cube distance, its extra hops spread evenly over all nodes.
// perRankSeconds: the hosts in input order, then one node of each role in first-seen order.
Prediction ProjectToCube(const std::vector<RankWork>& ranks, const MachineModel& model,
                         int dimension);

// The mean number of hops from a node of a d-cube to a uniformly chosen other node:
// d 2^(d-1) / (2^d - 1), which tends to d/2. Throws std::invalid_argument outside 1..7.
double MeanCubeDistance(int dimension);

}  // namespace setmpi
