// The query an auxiliary unit answers, in the parts that more than the AU use (the AU's own
// store is au/au_store.h): which unit a face goes to, the walk of a unit's boxes that the AU
// runs for a request and a PU with a cache (pu/cell_cache.h) runs over the boxes it holds,
// and FaceSource, the store as a PU of a merged rank (and the one-process walk,
// dist/remote_walk.h) asks it directly, without a message.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <vector>

#include "common/set/brick_walk.h"
#include "common/set/bricks.h"
#include "common/set/extent_pieces.h"
#include "common/set/ray_frame.h"
#include "common/set/structure.h"
#include "dist/messages.h"
#include "dist/slice_storage.h"

namespace setmpi {

// The slice a face lies on: the first slice at or above its position (faces are on slices;
// the pieces of the new marking may lie between them, and go to the next).
inline uint32_t SliceOfFace(const std::vector<float>& positions, float pos) {
    const size_t k = size_t(std::lower_bound(positions.begin(), positions.end(), pos) -
                            positions.begin());
    return uint32_t(std::min(k, positions.size() - 1));
}

// The faces of `pieces` on the slices unit `unit` holds (by the storage scheme), in the
// pieces' order: what one AU cuts for itself from the pieces every rank gets.
std::vector<BrickFace> FacesOfUnit(const std::vector<ExtentPiece>& pieces,
                                   const std::vector<float> positions[3],
                                   const SliceStorage& storage, int unit);

// --hot-slices: the candidates a unit reported per slice of its own (the faces its walks found
// the rays crossing), to show which slices the load gathers on.
struct SliceCount {
    uint32_t slice = 0;  // the global number (SliceStorage: x, then y, then z)
    float position = 0;
    uint64_t candidates = 0;
};

class SliceCounter {
public:
    SliceCounter() = default;
    // Over a unit's faces: each face counts for the slice FacesOfUnit dealt it by.
    SliceCounter(const std::vector<BrickFace>& faces, const std::vector<float> positions[3],
                 const SliceStorage& storage);
    bool On() const { return !slot_.empty(); }
    void Count(int axis, float pos) {
        const auto it = slot_.find(Key(axis, pos));
        if (it != slot_.end()) ++counts_[it->second].candidates;
    }
    // The slices counted, in slice order; slices no candidate came from are left out.
    std::vector<SliceCount> Counts() const;

private:
    static uint64_t Key(int axis, float pos) {
        uint32_t bits;
        std::memcpy(&bits, &pos, sizeof bits);
        return (uint64_t(axis) << 32) | bits;
    }
    std::unordered_map<uint64_t, uint32_t> slot_;  // (axis, face position) -> counts_ index
    std::vector<SliceCount> counts_;
};

struct AuCounters {
    uint64_t requests = 0, steps = 0, rejected = 0, candidates = 0;
    uint64_t boxesServed = 0;  // box lists sent to PU caches (--cache-cells)
};

// The part of a window [ta, tb] inside `faceBox` (widened by the tolerance, as the
// structure's box is for a whole walk): outside it no face of a unit is crossed. False when
// the window misses the box.
inline bool ClipToFaceBox(const Aabb& faceBox, const SetRayFrame& frame, float ta, float tb,
                          float& from, float& to) {
    float t0, t1;
    if (!IntersectBox(faceBox, frame.o, frame.inv,
                      Interval{ta - frame.Tolerance(ta), tb + frame.Tolerance(tb)}, t0, t1)) {
        return false;
    }
    from = std::max(ta, t0);
    to = std::min(tb, t1);
    return true;
}

// Appends to `out` the objects whose faces in `contents` (laid out by `layout`) the ray
// crosses in the window, with their t.
template <typename Contents>
void CollectFromBoxes(const BrickIndex& layout, const Contents& contents, const Aabb& faceBox,
                      const SetRayFrame& frame, float ta, float tb, std::vector<Candidate>& out,
                      AuCounters& counters, SliceCounter* slices = nullptr) {
    float from, to;
    if (!ClipToFaceBox(faceBox, frame, ta, tb, from, to)) return;
    auto collect = [&](uint32_t id, float t, int axis, float pos, float&) {
        out.push_back(Candidate{id, t});
        if (slices) slices->Count(axis, pos);
        return false;
    };
    WalkBoxes(layout, contents, frame, from, to, collect, counters.steps, counters.rejected, nullptr);
}

// The box the faces reach, grown by the margin of a structure of size `scale`.
Aabb FaceBox(const std::vector<BrickFace>& faces, float scale);

// Whether the brick walk is exact for this ray (BrickIndex::margin): else the slice walk.
inline bool BricksUsable(const SetRayFrame& frame, float margin) {
    return 3.0f * frame.Tolerance(frame.tEnd) <= margin;
}

// A unit's faces as the ones who ask see them: au/au_store.h's AuStore, asked by the PU of
// its own rank and by the one-process walk (one virtual call per window, not per face).
class FaceSource {
public:
    virtual ~FaceSource() = default;
    // Appends to `out` every object whose face on this unit's slices the ray of `frame`
    // crosses at t in [ta - tolerance, tb]; `bricks` false takes the face-by-face walk.
    virtual void Collect(const SetRayFrame& frame, float ta, float tb, bool bricks,
                         std::vector<Candidate>& out, AuCounters& counters) const = 0;
    // The box its faces reach, and its bricks (a PU's cache walks their grids itself).
    virtual const Aabb& FaceBox() const = 0;
    virtual const BrickIndex& Bricks() const = 0;
};

}  // namespace setmpi
