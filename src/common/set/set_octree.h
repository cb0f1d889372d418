// SET inside an octree (dissertation 8.4, `--accel set-octree`): "an oct tree is used to
// isolate the blank volumes and SET is applied for all the non-blank nodes". The octree
// (accel/octree.h) splits while a node holds more than --set-octree-bucket objects; every
// non-blank leaf gets a SET of its own over the objects that overlap it, so its slices and
// cells are local to the leaf. A ray walks the leaves in order (accel/octree_walk.h) and asks
// each non-blank leaf's SET for the nearest hit of that leaf's objects; the walk stops where
// the octree's own stops, so the answer is brute force's (the same argument: a leaf's test
// covers the whole ray, only which objects are tested is the leaf's).
//
// An object in more than kSpreadLeaves leaves (a ground polygon under the whole scene) would
// make every leaf's SET as large as the scene's box: such objects are kept out of the leaves
// and tested once per ray, before the walk, which its stopping rule then takes into account
// (a hit found so far is a hit found in an earlier leaf).
#pragma once

#include <memory>
#include <vector>

#include "common/accel/accel.h"
#include "common/accel/octree.h"
#include "common/set/tracer.h"

namespace setmpi {

class SetOctree : public Accelerator {
public:
    // Keeps a reference to `scene`. Throws UsageError for bad octree options.
    SetOctree(const Scene& scene, const SetOptions& options, const OctreeOptions& octree);

    std::string Name() const override { return "set-octree"; }
    Hit Intersect(const Ray& ray, TraceContext& ctx) const override;
    bool Occluded(const Ray& ray, TraceContext& ctx) const override;
    // The octree, every leaf's SET and the copies of its objects.
    size_t Bytes() const override;

    // Per level of the octree (the root is level 0).
    struct Level {
        size_t leaves = 0;       // leaves at this level
        size_t blankLeaves = 0;  // of them without objects: bypassed (no SET)
        size_t setLeaves = 0;    // of them with a SET (not blank, nor only spread objects)
        size_t references = 0;   // objects over its non-blank leaves (an object may be in several)
        size_t setBytes = 0;     // its leaves' SETs and object copies
    };
    const std::vector<Level>& Levels() const { return levels_; }
    // The objects tested once per ray instead of in the leaves (in id order).
    const std::vector<uint32_t>& Spread() const { return spread_; }
    static constexpr uint32_t kSpreadLeaves = 16;
    const Octree& Tree() const { return octree_; }

private:
    // A non-blank leaf: its objects as a scene of their own (ids in the scene's order), and
    // the SET over them.
    struct Leaf {
        Scene scene;
        std::vector<uint32_t> sceneIds;  // local id -> the scene's primitive id
        std::unique_ptr<SetTracer> set;
    };

    // Tests the spread objects (kAnyHit: until one hits), keeping the nearest hit in best.
    template <bool kAnyHit>
    bool TestSpread(const Ray& ray, TraceContext& ctx, Hit& best) const;

    const Scene& scene_;
    Octree octree_;
    std::vector<int32_t> leafOfNode_;  // octree node -> index into leaves_, -1 if blank
    std::vector<std::unique_ptr<Leaf>> leaves_;
    std::vector<Level> levels_;
    std::vector<uint32_t> spread_;
};

// The scene holding only primitives `ids` (in increasing order) of `scene`, in that order and
// with the same geometry, frame and flags: every primitive's test gives the same t in both.
// Materials, lights and the camera are not copied (shading reads the whole scene).
Scene SubScene(const Scene& scene, const uint32_t* ids, size_t n);

}  // namespace setmpi
