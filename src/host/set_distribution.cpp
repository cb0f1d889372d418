#include "host/set_distribution.h"

#include <chrono>

#include "common/set/extent_pieces.h"
#include "common/set/marks.h"
#include "common/set/structure.h"
#include "dist/face_query.h"

namespace setmpi {

SetDistribution DistributeSet(const Scene& scene, const SetOptions& set,
                              const DistributedOptions& dist, int nAus) {
    const auto t0 = std::chrono::steady_clock::now();
    SetOptions so = set;
    so.walk = SetWalk::kBricks;  // the units hold faces for the brick walk
    // The units hold extent faces and the PUs walk slice positions: no slice's contents are
    // needed anywhere, so none are built.
    SetStructure structure(scene, so, SetStructure::DeferSlices{});
    structure.PlaceSlicePositions();
    SetDistribution d;
    d.box = structure.Box();
    d.scale = structure.Scale();
    for (int a = 0; a < 3; ++a) d.positions[a] = structure.Positions(a);
    d.pieces = ExtentPieces(structure, (so.marking & kMarkNew) != 0);
    d.extents = structure.Extents();
    const size_t counts[3] = {structure.NumSlices(0), structure.NumSlices(1), structure.NumSlices(2)};
    d.storage = SliceStorage(dist.storage, dist.k, nAus, counts);
    d.facesPerAu.assign(size_t(nAus), {});
    const SetStats& st = structure.Stats();
    for (int a = 0; a < 3; ++a) d.facts.slices[a] = st.slices[a];
    d.facts.duplicatesRemoved = st.duplicatesRemoved;
    d.structureBytes = structure.Bytes();
    d.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return d;
}

Aabb CutUnitShare(SetDistribution& d, int unit) {
    std::vector<BrickFace>& faces = d.facesPerAu[size_t(unit)];
    faces = FacesOfUnit(d.pieces, d.positions, d.storage, unit);
    return FaceBox(faces, d.scale);
}

}  // namespace setmpi
