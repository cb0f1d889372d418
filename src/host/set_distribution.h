// The preprocessing of the request scheme (dissertation 8.3.1): what every PU needs (the slice
// positions, the extents: PuSetView) and what each AU holds (the extent faces on its share of
// the slices, by the storage scheme). Under MPI the first AU builds the common part and every
// AU cuts its own faces from it (src/app/set_exchange.cpp); in one process a test uses the
// parts as they are. Each rank makes its roles from them (app/rank_roles.h).
#pragma once

#include <memory>
#include <vector>

#include "common/factory/accel_factory.h"
#include "common/set/bricks.h"
#include "common/set/set_options.h"
#include "dist/dist_settings.h"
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

// Builds what every rank of PARALLEL_SET needs of SET for `scene`: the slice positions,
// extents and their pieces (the brick walk's faces, whatever `set` names; no slice contents)
// and the storage scheme of `dist` over `nAus` units. The units' faces and boxes are empty:
// each unit cuts its own (CutUnitShare).
SetDistribution DistributeSet(const Scene& scene, const SetOptions& set,
                              const DistributedOptions& dist, int nAus);

// Unit `unit`'s share: its faces into d.facesPerAu[unit]; returns the box they reach (the
// PUs' d.unitBoxes[unit], which every unit's box must reach every rank for).
Aabb CutUnitShare(SetDistribution& d, int unit);

}  // namespace setmpi
