#include "common/set/unmark.h"

#include <algorithm>
#include <atomic>
#include <stdexcept>

namespace setmpi {

UnmarkIndex::UnmarkIndex(const SetStructure& set) : set_(&set) {
    static std::atomic<uint64_t> serials{0};
    serial_ = ++serials;
    uint64_t total = 0;
    for (int a = 0; a < 3; ++a) {
        base_[a].resize(set.NumSlices(a));
        for (uint32_t k = 0; k < set.NumSlices(a); ++k) {
            base_[a][k] = uint32_t(total);
            total += set.GetSlice(a, k).ids.size();
        }
    }
    if (total >= kDeleted) throw std::length_error("--repeat-check unmark: more than 2^32 - 1 list entries");
    total_ = uint32_t(total);

    occStart_.assign(set.GetScene().NumPrims() + 1, 0);
    for (int a = 0; a < 3; ++a)
        for (uint32_t k = 0; k < set.NumSlices(a); ++k)
            for (uint32_t id : set.GetSlice(a, k).ids) ++occStart_[id + 1];
    for (size_t i = 1; i < occStart_.size(); ++i) occStart_[i] += occStart_[i - 1];
    occPos_.resize(total_);
    std::vector<uint32_t> fill(occStart_.begin(), occStart_.end() - 1);
    for (int a = 0; a < 3; ++a) {
        for (uint32_t k = 0; k < set.NumSlices(a); ++k) {
            const std::vector<uint32_t>& ids = set.GetSlice(a, k).ids;
            for (uint32_t q = 0; q < ids.size(); ++q) occPos_[fill[ids[q]]++] = base_[a][k] + q;
        }
    }
}

void UnmarkIndex::BeginRay(TraceContext& ctx) const {
    if (ctx.unmarkIndex != serial_) {
        ctx.unmarkLists.resize(total_);
        for (int a = 0; a < 3; ++a) {
            for (uint32_t k = 0; k < set_->NumSlices(a); ++k) {
                const std::vector<uint32_t>& ids = set_->GetSlice(a, k).ids;
                std::copy(ids.begin(), ids.end(), ctx.unmarkLists.begin() + base_[a][k]);
            }
        }
        ctx.unmarkIndex = serial_;
    }
    ctx.unmarkedIds.clear();
}

void UnmarkIndex::Unmark(uint32_t id, TraceContext& ctx) const {
    const uint32_t begin = occStart_[id], end = occStart_[id + 1];
    if (begin == end) return;
    for (uint32_t p = begin; p < end; ++p) ctx.unmarkLists[occPos_[p]] = kDeleted;
    ctx.unmarkedIds.push_back(id);
}

void UnmarkIndex::Restore(TraceContext& ctx) const {
    for (uint32_t id : ctx.unmarkedIds) {
        for (uint32_t p = occStart_[id]; p < occStart_[id + 1]; ++p) ctx.unmarkLists[occPos_[p]] = id;
    }
    ctx.unmarkedIds.clear();
}

size_t UnmarkIndex::Bytes() const {
    return (base_[0].size() + base_[1].size() + base_[2].size() + occStart_.size() + occPos_.size()) *
           sizeof(uint32_t);
}

}  // namespace setmpi
