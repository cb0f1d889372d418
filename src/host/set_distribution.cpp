#include "host/set_distribution.h"

#include <chrono>

#include "common/set/marks.h"
#include "common/set/structure.h"

namespace setmpi {

SetDistribution DistributeSet(const Scene& scene, const Options& options, int nAus) {
    const auto t0 = std::chrono::steady_clock::now();
    SetOptions so = ToSetOptions(options);
    so.walk = SetWalk::kBricks;  // the units hold faces for the brick walk
    const SetStructure set(scene, so);
    SetDistribution d;
    d.box = set.Box();
    d.scale = set.Scale();
    for (int a = 0; a < 3; ++a) d.positions[a] = set.Positions(a);
    d.pieces = ExtentPieces(set, (so.marking & kMarkNew) != 0);
    d.extents = set.Extents();
    const size_t counts[3] = {set.NumSlices(0), set.NumSlices(1), set.NumSlices(2)};
    d.storage = SliceStorage(options.dist.storage, options.dist.k, nAus, counts);
    d.facesPerAu = SplitFaces(d.pieces, set, d.storage);
    for (const auto& faces : d.facesPerAu) d.unitBoxes.push_back(FaceBox(faces, d.scale));
    const SetStats& st = set.Stats();
    for (int a = 0; a < 3; ++a) d.facts.slices[a] = st.slices[a];
    d.facts.duplicatesRemoved = st.duplicatesRemoved;
    d.facts.cells = st.cells;
    d.facts.emptyCells = st.emptyCells;
    d.structureBytes = set.Bytes();
    d.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return d;
}

RankRoles MakeRankRoles(Router& router, const RankLayout& layout, const Options& options,
                        const Scene& scene, const FrameSpec& frame, SetDistribution& parts,
                        FrameBuffers* hostBuffers, ProgressBar* progress) {
    RankRoles r;
    const int rank = router.Rank();
    const unsigned roles = layout.roles[size_t(rank)];
    if (roles & kRoleAu) {
        const int unit = layout.auIndex[size_t(rank)];
        const BrickSizing sizing = options.brickGrid == BrickGrid::kFine ? kBrickSizingFine : kBrickSizingCoarse;
        SliceCounter counter;
        if (options.dist.hotSlices > 0) {
            counter = SliceCounter(parts.facesPerAu[size_t(unit)], parts.positions, parts.storage);
        }
        r.store = std::make_unique<AuStore>(std::move(parts.facesPerAu[size_t(unit)]), parts.box,
                                            parts.scale, sizing);
        r.store->CountSlices(std::move(counter));
        r.au = std::make_unique<AuRole>(router, *r.store);
    }
    if (roles & kRolePu) {
        r.view = std::make_unique<PuSetView>(scene, parts.box, parts.scale, parts.positions,
                                             parts.pieces, parts.extents, options.marking,
                                             parts.storage);
        r.view->firstWindow = options.dist.firstWindow;
        r.view->unitBoxes = parts.unitBoxes;
        r.pu = std::make_unique<PuRole>(router, layout, options, scene, frame, *r.view,
                                        r.store.get());
    }
    if (roles & kRoleHost) {
        r.host = std::make_unique<HostRole>(router, layout, options, *hostBuffers, progress);
    }
    r.node = std::make_unique<Node>(router, layout, r.host.get(), r.pu.get(), r.au.get());
    return r;
}

}  // namespace setmpi
