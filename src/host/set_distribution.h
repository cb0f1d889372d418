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

// Whether DistributeSet also deals the faces to the units (one process, tests), or leaves
// that to each unit (FacesOfUnit: the distributed set-up, where every AU cuts its own share).
enum class SplitUnits { kAll, kNone };

// Builds what PARALLEL_SET's ranks need of SET for `scene`: the slice positions, extents and
// their pieces (the brick walk's faces, whatever `set` names; no slice contents), and with
// kAll the faces cut for `nAus` units by the storage scheme of `dist`.
SetDistribution DistributeSet(const Scene& scene, const SetOptions& set,
                              const DistributedOptions& dist, int nAus,
                              SplitUnits split = SplitUnits::kAll);

}  // namespace setmpi
