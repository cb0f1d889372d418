#include "dist/node_memory.h"

#include <algorithm>
#include <cstdio>
#include <vector>


namespace setmpi {
namespace {

uint64_t AuBudget(const DistributedOptions& dist) {
    return dist.roles == Roles::kMerged ? dist.nodeMemoryBytes / 2 : dist.nodeMemoryBytes;
}

}  // namespace

std::string ByteSizeText(uint64_t bytes) {
    char buf[64];
    if (bytes < (1ull << 20)) {
        std::snprintf(buf, sizeof buf, "%.0f KB", double(bytes) / 1024.0);
    } else if (bytes < (1ull << 30)) {
        std::snprintf(buf, sizeof buf, "%.1f MB", double(bytes) / double(1 << 20));
    } else {
        std::snprintf(buf, sizeof buf, "%.2f GB", double(bytes) / double(1 << 30));
    }
    return buf;
}

uint64_t NodeCacheBudget(const DistributedOptions& dist) {
    return dist.roles == Roles::kMerged ? dist.nodeMemoryBytes / 2 : dist.nodeMemoryBytes;
}

std::string AuShareRefusal(const RankLayout& layout, const DistributedOptions& dist,
                           const std::vector<uint64_t>& auBytesByRank) {
    const uint64_t budget = AuBudget(dist);
    uint64_t total = 0, largest = 0;
    int worst = -1;
    for (int au : layout.aus) {
        const uint64_t b = auBytesByRank[size_t(au)];
        total += b;
        if (b > largest) {
            largest = b;
            worst = au;
        }
    }
    if (worst < 0 || largest <= budget) return "";
    // The shares shrink about as 1 / AUs, unevenly as they are: the largest scaled to fit, and
    // never fewer than the total over the budget.
    const uint64_t m = layout.aus.size();
    const uint64_t needed =
        budget > 0 ? std::max((total + budget - 1) / budget, (largest * m + budget - 1) / budget) : 0;
    const std::string limit = dist.nodeMemoryName.empty()
                                  ? ByteSizeText(dist.nodeMemoryBytes)
                                  : dist.nodeMemoryName + " (" + ByteSizeText(dist.nodeMemoryBytes) + ")";
    return "--node-memory " + limit + ": the AU on rank " + std::to_string(worst) + " would hold " +
           ByteSizeText(largest) + " of the structure's " + ByteSizeText(total) + " over " +
           std::to_string(layout.aus.size()) + " AU(s), more than the " + ByteSizeText(budget) +
           (dist.roles == Roles::kMerged ? " a merged rank leaves its AU" : " a node holds") +
           "; it needs at least " + std::to_string(needed) +
           " AUs (more ranks and --au), or more node memory";
}

}  // namespace setmpi
