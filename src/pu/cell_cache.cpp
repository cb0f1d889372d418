#include "pu/cell_cache.h"

#include <algorithm>

#include "common/util/byte_pack.h"

namespace setmpi {

UnitLayout LayoutOf(const FaceSource& store) {
    UnitLayout l;
    const BrickIndex& b = store.Bricks();
    l.grids.coarse = b.coarse;
    l.grids.fine = b.fine;
    l.grids.margin = b.margin;
    const size_t nBoxes = b.start.empty() ? 0 : (b.start.size() - 1) / kFaceKinds;
    l.nonEmpty.resize(nBoxes);
    for (size_t box = 0; box < nBoxes; ++box) {
        l.nonEmpty[box] = b.start[kFaceKinds * box] != b.start[kFaceKinds * (box + 1)];
    }
    l.faceBox = store.FaceBox();
    return l;
}

std::vector<char> PackLayout(const UnitLayout& l) {
    BytePacker p;
    p.Fields(l.grids.coarse, l.grids.fine, l.grids.margin, l.nonEmpty, l.faceBox);
    return p.bytes;
}

UnitLayout UnpackLayout(const std::vector<char>& bytes) {
    ByteReader r(bytes);
    UnitLayout l;
    r.Fields(l.grids.coarse, l.grids.fine, l.grids.margin, l.nonEmpty, l.faceBox);
    return l;
}

BoxPtr CellCache::Find(uint32_t unit, uint32_t box) {
    const auto it = map_.find(KeyOf(unit, box));
    if (it == map_.end()) {
        ++misses_;
        return nullptr;
    }
    ++hits_;
    lru_.splice(lru_.begin(), lru_, it->second);
    return it->second->second;
}

void CellCache::EvictOldest() {
    bytes_ -= BoxBytes(*lru_.back().second);
    map_.erase(lru_.back().first);
    lru_.pop_back();
    ++evictions_;
}

void CellCache::Insert(uint32_t unit, uint32_t box, BoxPtr contents) {
    if (capacity_ == 0) return;
    const Key key = KeyOf(unit, box);
    const auto it = map_.find(key);
    if (it != map_.end()) {
        bytes_ -= BoxBytes(*it->second->second);
        bytes_ += BoxBytes(*contents);
        it->second->second = std::move(contents);
        lru_.splice(lru_.begin(), lru_, it->second);
    } else {
        bytes_ += BoxBytes(*contents);
        lru_.emplace_front(key, std::move(contents));
        map_[key] = lru_.begin();
    }
    // A box larger than the whole budget is not kept either (the ray that asked for it has
    // it in hand).
    while (!lru_.empty() && (map_.size() > capacity_ || bytes_ > capacityBytes_)) EvictOldest();
    peakBytes_ = std::max(peakBytes_, bytes_);
}

}  // namespace setmpi
