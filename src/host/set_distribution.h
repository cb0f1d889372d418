// The host's preprocessing for a distributed run (dissertation 8.3.1): SET is built once, on
// the host, and cut into what every PU needs (the slice positions, the extents: PuSetView)
// and what each AU holds (the extent faces on its share of the slices, by the storage scheme).
// Under MPI the host sends these parts out (src/app); in one process a test uses them as they are.
#pragma once

#include <memory>
#include <vector>

#include "common/factory/accel_factory.h"
#include "au/au_role.h"
#include "host/host_role.h"
#include "host/node.h"
#include "pu/pu_role.h"
#include "dist/rank_layout.h"
#include "common/set/bricks.h"
#include "dist/remote_walk.h"
#include "dist/slice_storage.h"

namespace setmpi {

struct SetDistribution {
    Aabb box;
    float scale = 1;
    std::vector<float> positions[3];
    std::vector<ExtentPiece> pieces;
    std::vector<Aabb> extents;
    SliceStorage storage;
    std::vector<std::vector<BrickFace>> facesPerAu;  // on the host all; elsewhere the own only
    std::vector<Aabb> unitBoxes;                     // per AU, the box its faces reach
    StructureFacts facts;
    size_t structureBytes = 0;  // the whole structure on the host, before it is cut up
    double buildSeconds = 0;
};

// Builds SET for `scene` and cuts it for `nAus` units.
SetDistribution DistributeSet(const Scene& scene, const Options& options, int nAus);

// What one rank runs, made from its parts of the distribution.
struct RankRoles {
    std::unique_ptr<AuStore> store;
    std::unique_ptr<PuSetView> view;
    std::unique_ptr<AuRole> au;
    std::unique_ptr<PuRole> pu;
    std::unique_ptr<HostRole> host;
    std::unique_ptr<Node> node;
};

// `hostBuffers` and `progress` are used on the host only.
RankRoles MakeRankRoles(Router& router, const RankLayout& layout, const Options& options,
                        const Scene& scene, const FrameSpec& frame, SetDistribution& parts,
                        FrameBuffers* hostBuffers, ProgressBar* progress);

}  // namespace setmpi
