// The set-up of a distributed run over MPI collectives (dissertation 8.3.1): the host builds
// SET (host/set_distribution.h) and sends every rank the slice positions and the extents,
// and each AU the faces of its slices; with --cache-cells every AU's box layout then goes to
// every rank.
#pragma once

#include <memory>

#include "app/options.h"
#include "common/set/tracer.h"
#include "app/rank_roles.h"
#include "comm/node_shared.h"
#include "dist/rank_layout.h"
#include "host/set_distribution.h"

namespace setmpi {

// The cached scheme's set-up (--scheme cached): SET's brick walk built once, on the first
// AU, and sent whole to every rank that traces (pu/cached_pu.h).
struct CachedSetup {
    std::unique_ptr<SetTracer> tracer;  // on the ranks that trace; null elsewhere
    // The arrays the tracer reads, one copy per machine: the bricks' offsets and blocks and
    // the Initial_List locator's pieces, bins and ids (SharedPart).
    std::unique_ptr<NodeSharedBytes> arrays;
    // Collective over each machine's ranks, once the tracing is over.
    void Release() {
        if (arrays) arrays->Free();
    }
    StructureFacts facts;
    size_t structureBytes = 0;  // what the builder's tracer holds
    double buildSeconds = 0;
};

// Collective: every rank calls it.
CachedSetup ShareBricks(const Scene& scene, const Options& options, const RankLayout& layout,
                        int rank);

// Collective: every rank calls it. The host keeps only what its own roles need.
SetDistribution ShareStructure(const Scene& scene, const Options& options,
                               const RankLayout& layout, int rank);

// Collective: every rank passes its AU share's bytes (0 if it is no AU). If some AU's share
// exceeds what --node-memory leaves it, every rank throws UsageError (exit 2) with
// AuShareRefusal's message.
void CheckAuShares(const RankLayout& layout, const DistributedOptions& dist, uint64_t auBytes,
                   int rank);

// Collective: every AU's box layout to every PU (a PU with a cache walks them itself).
void ShareUnitLayouts(const RankLayout& layout, RankRoles& roles);

}  // namespace setmpi
