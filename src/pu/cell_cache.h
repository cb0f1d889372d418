// --cache-cells N: a processor unit's cache of the cells it has received (dissertation 8.3.3
// without it: every object list is asked for). The unit cached is one box of an AU's bricks
// with all its faces; with a cache, the PU walks each AU's boxes itself (it knows their
// layout: UnitLayout) and asks only for the boxes it does not hold, so rays that pass where
// earlier rays passed need no message. Least recently used boxes go first.
#pragma once

#include <cstddef>
#include <cstdint>
#include <list>
#include <memory>
#include <unordered_map>
#include <vector>

#include "common/set/bricks.h"
#include "dist/face_query.h"

namespace setmpi {

// What a PU knows of an AU's bricks: the grids (no faces), which boxes hold any, and the box
// its faces reach.
struct UnitLayout {
    BrickIndex grids;            // coarse and fine grids only: start and records are empty
    std::vector<uint8_t> nonEmpty;  // per fine box
    Aabb faceBox;
};

UnitLayout LayoutOf(const FaceSource& store);
std::vector<char> PackLayout(const UnitLayout& layout);
UnitLayout UnpackLayout(const std::vector<char>& bytes);

// One box's faces, by kind, in the readers' order (as in BrickIndex: blocks of four).
struct CachedBox {
    uint32_t start[kFaceKinds + 1] = {};
    std::vector<FaceBlock> blocks;
};
using BoxPtr = std::shared_ptr<const CachedBox>;

// What a cached box takes of a node's memory (--node-memory counts it).
inline size_t BoxBytes(const CachedBox& box) {
    return sizeof(CachedBox) + box.blocks.size() * sizeof(FaceBlock);
}

class CellCache {
public:
    // At most `capacity` boxes and `capacityBytes` bytes of them (BoxBytes); the least
    // recently used go first.
    explicit CellCache(size_t capacity, size_t capacityBytes = SIZE_MAX)
        : capacity_(capacity), capacityBytes_(capacityBytes) {}
    // The box, refreshed as most recently used; null (a miss) when not held.
    BoxPtr Find(uint32_t unit, uint32_t box);
    void Insert(uint32_t unit, uint32_t box, BoxPtr contents);
    uint64_t Hits() const { return hits_; }
    uint64_t Misses() const { return misses_; }
    uint64_t Evictions() const { return evictions_; }
    size_t Size() const { return map_.size(); }
    size_t Bytes() const { return bytes_; }
    size_t PeakBytes() const { return peakBytes_; }

private:
    using Key = uint64_t;
    static Key KeyOf(uint32_t unit, uint32_t box) { return (uint64_t(unit) << 32) | box; }
    void EvictOldest();
    size_t capacity_, capacityBytes_;
    std::list<std::pair<Key, BoxPtr>> lru_;  // front: most recent
    std::unordered_map<Key, std::list<std::pair<Key, BoxPtr>>::iterator> map_;
    uint64_t hits_ = 0, misses_ = 0, evictions_ = 0;
    size_t bytes_ = 0, peakBytes_ = 0;
};

// Walk contents: records the boxes a window passes through that hold faces (and reads none).
struct BoxCollector {
    const std::vector<uint8_t>* nonEmpty;
    std::vector<uint32_t>* boxes;
    bool Empty(size_t box) const {
        if ((*nonEmpty)[box]) boxes->push_back(uint32_t(box));
        return true;
    }
    void Faces(size_t, int, const FaceBlock*& b, const FaceBlock*& e) const { b = e = nullptr; }
};

// Walk contents: the boxes a window needs, all at hand.
struct FetchedContents {
    const std::vector<uint8_t>* nonEmpty;
    const std::unordered_map<uint32_t, BoxPtr>* boxes;
    bool Empty(size_t box) const { return !(*nonEmpty)[box]; }
    void Faces(size_t box, int kind, const FaceBlock*& b, const FaceBlock*& e) const {
        const CachedBox& c = *boxes->at(uint32_t(box));
        b = c.blocks.data() + c.start[kind];
        e = c.blocks.data() + c.start[kind + 1];
    }
};

}  // namespace setmpi
