// Glassner's (1984) octree, as the dissertation's comparison baseline used it (sections 4.4,
// 7.4, 7.9): a cube around the scene split into eight octants while a node holds more than
// `bucketSize` objects, the height is below `maxHeight` and the cube is larger than the minimum
// voxel; rays move from leaf to leaf by point location from the root.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/accel/accel.h"
#include "common/accel/octree_options.h"

namespace setmpi {

struct OctreeStats {
    size_t nodes = 0;
    size_t leaves = 0;
    size_t emptyLeaves = 0;
    int maxDepth = 0;      // the deepest leaf (the root is depth 0)
    size_t refs = 0;       // object references over all leaves
    double buildSeconds = 0.0;
};

class Octree : public Accelerator {
public:
    // Throws UsageError for options outside 0 <= maxHeight <= kMaxOctreeHeight,
    // bucketSize >= 0, minVoxelFraction >= 0. Keeps a reference to `scene`.
    explicit Octree(const Scene& scene, const OctreeOptions& options = {});

    std::string Name() const override { return "octree"; }
    Hit Intersect(const Ray& ray, TraceContext& ctx) const override;
    bool Occluded(const Ray& ray, TraceContext& ctx) const override;
    // Nodes plus the object-id array.
    size_t Bytes() const override;

    const OctreeStats& Stats() const { return stats_; }
    const OctreeOptions& Options() const { return options_; }
    // The root cube (scene.bounds made a cube about its centre, never smaller than the box).
    const Aabb& Root() const { return root_; }

    // Eight bytes: an internal node's children are the eight consecutive nodes from `first`
    // (octant index = bit 0 upper in x, bit 1 in y, bit 2 in z); a leaf's objects are
    // ids[first, first + count). The bounds are not stored: the descent rebuilds them from the
    // root with the same midpoint arithmetic as the build, so they are bit-identical.
    struct Node {
        uint32_t first = 0;
        uint32_t count = 0;
    };
    static constexpr uint32_t kInternal = UINT32_MAX;

    // The leaves a ray passes through, in order (octree_walk.h): test(node, leaf, best) keeps in
    // best the nearest hit of the leaf's objects on the whole ray and returns whether it found
    // any; the walk stops where no later leaf can hold a nearer hit (kAnyHit: at the first).
    template <bool kAnyHit, typename LeafTest>
    bool WalkLeaves(const Ray& ray, TraceContext& ctx, Hit& best, LeafTest&& test) const;
    // f(node, depth, ids, count) for every leaf, depth first (octree_walk.h).
    template <typename F>
    void ForEachLeaf(F&& f) const;
    size_t NumNodes() const { return nodes_.size(); }

private:
    template <bool kAnyHit>
    bool Traverse(const Ray& ray, TraceContext& ctx, Hit& best) const;

    const Scene& scene_;
    OctreeOptions options_;
    Aabb root_;
    std::vector<Node> nodes_;
    std::vector<uint32_t> ids_;
    OctreeStats stats_;
};

// The root cube of the octree for a scene box: centred on the box, edge = its largest extent,
// widened where rounding of centre +- half-edge would cut into the box. Empty for an empty box.
Aabb OctreeRootBox(const Aabb& sceneBounds);

// An upper bound on Octree(scene, options).Bytes() for the memory guard before building:
// EstimateOctreeBytes(scene, options, limit) <= limit exactly when the octree fits in `limit`
// bytes, so a guard calls it with its budget. Without a limit it is the closed form below.
//
// The closed form, O(N * D) time and O(D) memory, with D the deepest level a split can reach
// and e_d = rootEdge / 2^d: an object whose box has extents x_a overlaps at most
// R_d = prod_a min(2^d, floor(x_a / e_d) + 2) closed cells of level d. Every leaf reference
// maps to a distinct cell of level D (leaves are disjoint), so refs <= sum R_D. A node is split
// only while it holds more than bucketSize (B) objects, so level d has at most
// I_d = min(8 I_{d-1}, sum R_d / (B + 1)) internal nodes (I_0 <= 1), each adding eight nodes:
// nodes <= 1 + 8 sum_{d<D} I_d. Bytes = 8 nodes + 4 refs. This is exact when large objects
// overlap everywhere (every level-D cell is then a leaf) but loose on ordinary scenes, where
// leaves stop where the crowding ends: 10-10000x on the SPD scenes at height 10.
//
// Only when the closed form exceeds `limit` is the exact figure needed: a dry run of the build
// (the same recursion counting instead of storing; about the build's time, 0.01-0.1 s on the
// SPD scenes, and (D + 1) * 4 * N bytes of temporaries) counts it, and stops as soon as the
// count passes `limit`. The build itself peaks at up to three times Bytes() (vector growth
// and the final shrink) plus the same temporaries. Throws UsageError for bad options.
size_t EstimateOctreeBytes(const Scene& scene, const OctreeOptions& options,
                           size_t limit = SIZE_MAX);

}  // namespace setmpi
