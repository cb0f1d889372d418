#include "app/rank_roles.h"

#include "app/settings.h"

namespace setmpi {

RankRoles MakeRankRoles(Router& router, const RankLayout& layout, const Options& options,
                        const Scene& scene, const FrameSpec& frame, SetDistribution& parts,
                        FrameBuffers* hostBuffers, ProgressBar* progress) {
    RankRoles r;
    const int rank = router.Rank();
    const unsigned roles = layout.roles[size_t(rank)];
    if (roles & kRoleAu) {
        const int unit = layout.auIndex[size_t(rank)];
        // As the one process sizes its bricks (a byte budget aside: node memory rules here).
        const BrickSizing sizing = SizingFor(
            options.accel.set, parts.pieces.size(),
            options.accel.set.brickGrid == BrickGrid::kFine ? BrickGrid::kFine : BrickGrid::kCoarse);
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
                                             parts.pieces, parts.extents, options.accel.set.marking,
                                             parts.storage);
        r.view->firstWindow = options.dist.firstWindow;
        r.view->unitBoxes = parts.unitBoxes;
        r.pu = std::make_unique<PuRole>(router, layout, RoleSettingsOf(options), scene, frame,
                                        *r.view,
                                        r.store.get());
    }
    if (roles & kRoleHost) {
        r.host = std::make_unique<HostRole>(router, layout, RoleSettingsOf(options), *hostBuffers,
                                            progress);
    }
    r.node = std::make_unique<Node>(router, layout, r.host.get(), r.pu.get(), r.au.get());
    return r;
}

RankRoles MakeCachedRoles(Router& router, const RankLayout& layout, const Options& options,
                          const Scene& scene, const FrameSpec& frame, const Accelerator* tracer,
                          FrameBuffers* hostBuffers, ProgressBar* progress) {
    RankRoles r;
    const unsigned roles = layout.roles[size_t(router.Rank())];
    if (roles & kRolePu) {
        r.cachedPu = std::make_unique<CachedPu>(router, RoleSettingsOf(options), scene, frame,
                                                *tracer);
    }
    if (roles & kRoleHost) {
        r.host = std::make_unique<HostRole>(router, layout, RoleSettingsOf(options), *hostBuffers,
                                            progress);
    }
    r.node = std::make_unique<Node>(router, layout, r.host.get(), nullptr, nullptr,
                                    r.cachedPu.get());
    if (r.cachedPu) r.cachedPu->SetPoll([node = r.node.get()] { node->Poll(); });
    return r;
}

}  // namespace setmpi
