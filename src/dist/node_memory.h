// --node-memory: the iPSC node's memory as a limit on what PARALLEL_SET keeps on one rank
// (an AU's share of the structure, a PU's bricks or cached boxes; not the scene every rank
// reads, nor stacks and buffers). With merged roles a rank is PU and AU at once, and each
// part gets half.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dist/dist_settings.h"
#include "dist/rank_layout.h"

namespace setmpi {

// "512 KB", "4.0 MB", "1.23 GB".
std::string ByteSizeText(uint64_t bytes);

// The bytes a PU's box cache may hold under the limit.
uint64_t NodeCacheBudget(const DistributedOptions& dist);

// The message for an AU whose share exceeds what the limit leaves it, or "" when every AU's
// fits: it names that AU, its share, the whole structure and how many AUs would hold it
// (app/set_exchange.h's CheckAuShares stops every rank with it).
std::string AuShareRefusal(const RankLayout& layout, const DistributedOptions& dist,
                           const std::vector<uint64_t>& auBytesByRank);

}  // namespace setmpi
