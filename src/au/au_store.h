// What an auxiliary unit holds (dissertation 8.3.5): the faces of the extents on its share of
// the slices, gathered into bricks of its own (set/bricks.h), and the query it answers: the
// objects whose extent face a ray crosses, on its slices, within a window of t. That is the
// <ray, slice S> request of PARALLEL_SET step 4 for every slice of the unit the window
// crosses at once: the processor unit asks each unit once per window, not once per slice.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <vector>

#include "common/set/brick_walk.h"
#include "common/set/bricks.h"
#include "common/set/ray_frame.h"
#include "common/set/structure.h"
#include "dist/slice_storage.h"

namespace setmpi {

// An object whose extent face the ray crosses at t.
struct Candidate {
    uint32_t primId = 0;
    float t = 0;
};

// The slice a face lies on: the first slice at or above its position (faces are on slices;
// the pieces of the new marking may lie between them, and go to the next).
inline uint32_t SliceOfFace(const std::vector<float>& positions, float pos) {
    const size_t k = size_t(std::lower_bound(positions.begin(), positions.end(), pos) -
                            positions.begin());
    return uint32_t(std::min(k, positions.size() - 1));
}

// The faces of `pieces` dealt to the units that hold their slices.
std::vector<std::vector<BrickFace>> SplitFaces(const std::vector<ExtentPiece>& pieces,
                                               const SetStructure& set,
                                               const SliceStorage& storage);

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
    // Over a unit's faces: each face counts for the slice SplitFaces dealt it by.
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

class AuStore {
public:
    AuStore(std::vector<BrickFace> faces, const Aabb& box, float scale,
            const BrickSizing& sizing = kBrickSizingCoarse);
    // Appends to `out` every object whose face on this unit's slices the ray of `frame`
    // crosses at t in [ta - tolerance, tb] (some more may come, within the bricks' reach).
    // `bricks` false takes the face-by-face walk, for rays whose tolerance outgrows the
    // bricks' margin (BricksUsable).
    void Collect(const SetRayFrame& frame, float ta, float tb, bool bricks,
                 std::vector<Candidate>& out, AuCounters& counters) const;
    size_t NumFaces() const { return nFaces_; }
    // The box its faces reach (grown by the bricks' margin): a ray that misses it needs
    // nothing from this unit. With consecutive storage a unit's slices are a slab of the
    // scene, and its bricks cover only that.
    const Aabb& FaceBox() const { return faceBox_; }
    float Scale() const { return scale_; }
    const BrickIndex& Bricks() const { return bricks_; }
    size_t Bytes() const;
    // --hot-slices: count the candidates of every Collect by slice from now on.
    void CountSlices(SliceCounter counter) { slices_ = std::move(counter); }
    const SliceCounter& Slices() const { return slices_; }

private:
    // Statistics only, so Collect stays const for its callers.
    mutable SliceCounter slices_;
    BrickIndex bricks_;
    // The same faces by kind, in ascending position, for the face-by-face walk.
    std::vector<FaceRecord> byKind_[kFaceKinds];
    size_t nFaces_ = 0;
    float scale_ = 1;
    Aabb faceBox_;
};

// The box the faces reach, grown by the margin of a structure of size `scale`.
Aabb FaceBox(const std::vector<BrickFace>& faces, float scale);

// Whether the brick walk is exact for this ray (BrickIndex::margin): else the slice walk.
inline bool BricksUsable(const SetRayFrame& frame, float margin) {
    return 3.0f * frame.Tolerance(frame.tEnd) <= margin;
}

}  // namespace setmpi
