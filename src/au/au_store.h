// What an auxiliary unit holds (dissertation 8.3.5): the faces of the extents on its share of
// the slices, gathered into bricks of its own (set/bricks.h), and the query it answers
// (dist/face_query.h, which the PU's cache and the one-process walk share): the
// objects whose extent face a ray crosses, on its slices, within a window of t. That is the
// <ray, slice S> request of PARALLEL_SET step 4 for every slice of the unit the window
// crosses at once: the processor unit asks each unit once per window, not once per slice.
#pragma once

#include <cstdint>
#include <vector>

#include "common/set/bricks.h"
#include "common/set/ray_frame.h"
#include "dist/face_query.h"

namespace setmpi {

class AuStore final : public FaceSource {
public:
    AuStore(std::vector<BrickFace> faces, const Aabb& box, float scale,
            const BrickSizing& sizing = kBrickSizingCoarse);
    // Appends to `out` every object whose face on this unit's slices the ray of `frame`
    // crosses at t in [ta - tolerance, tb] (some more may come, within the bricks' reach).
    // `bricks` false takes the face-by-face walk, for rays whose tolerance outgrows the
    // bricks' margin (BricksUsable).
    void Collect(const SetRayFrame& frame, float ta, float tb, bool bricks,
                 std::vector<Candidate>& out, AuCounters& counters) const override;
    size_t NumFaces() const { return nFaces_; }
    // The box its faces reach (grown by the bricks' margin): a ray that misses it needs
    // nothing from this unit. With consecutive storage a unit's slices are a slab of the
    // scene, and its bricks cover only that.
    const Aabb& FaceBox() const override { return faceBox_; }
    float Scale() const { return scale_; }
    const BrickIndex& Bricks() const override { return bricks_; }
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

}  // namespace setmpi
