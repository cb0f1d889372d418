// The roles one rank of the distributed run plays (host, PU, AU; src/app/node.h steps them),
// made from its parts of the host's distribution (host/set_distribution.h): the role map of a
// rank, the one place that knows every role.
#pragma once

#include <memory>

#include "app/node.h"
#include "app/options.h"
#include "au/au_role.h"
#include "host/host_role.h"
#include "host/set_distribution.h"
#include "pu/cached_pu.h"
#include "pu/pu_role.h"

namespace setmpi {

// What one rank runs, made from its parts of the distribution.
struct RankRoles {
    std::unique_ptr<AuStore> store;
    std::unique_ptr<PuSetView> view;
    std::unique_ptr<AuRole> au;
    std::unique_ptr<PuRole> pu;
    std::unique_ptr<CachedPu> cachedPu;  // --scheme cached, instead of pu
    std::unique_ptr<HostRole> host;
    std::unique_ptr<Node> node;
};

// `hostBuffers` and `progress` are used on the host only.
RankRoles MakeRankRoles(Router& router, const RankLayout& layout, const Options& options,
                        const Scene& scene, const FrameSpec& frame, SetDistribution& parts,
                        FrameBuffers* hostBuffers, ProgressBar* progress);

// The cached scheme's roles: a host, and PUs over `tracer` (the bricks of the set-up); the
// AUs built those and hold nothing further.
RankRoles MakeCachedRoles(Router& router, const RankLayout& layout, const Options& options,
                          const Scene& scene, const FrameSpec& frame, const Accelerator* tracer,
                          FrameBuffers* hostBuffers, ProgressBar* progress);

}  // namespace setmpi
