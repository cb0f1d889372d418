#include "common/set/set_octree.h"

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "common/accel/octree_walk.h"
#include "common/geometry/primitives.h"

namespace setmpi {
namespace {

// Appends x to v; returns its index there.
template <typename T>
uint32_t Append(std::vector<T>& v, const T& x) {
    v.push_back(x);
    return uint32_t(v.size() - 1);
}

}  // namespace

Scene SubScene(const Scene& scene, const uint32_t* ids, size_t n) {
    Scene sub;
    sub.path = scene.path;
    sub.origin = scene.origin;
    sub.prims.reserve(n);
    sub.primBounds.reserve(n);
    for (size_t k = 0; k < n; ++k) {
        const uint32_t id = ids[k];
        PrimRef ref = scene.prims[id];
        switch (ref.kind) {
            case PrimKind::kSphere: ref.index = Append(sub.spheres, scene.spheres[ref.index]); break;
            case PrimKind::kTriangle:
                ref.index = Append(sub.triangles, scene.triangles[ref.index]);
                break;
            case PrimKind::kPolygon: {
                Polygon p = scene.polygons[ref.index];
                const auto from = scene.polygonVertices.begin() + p.firstVertex;
                p.firstVertex = uint32_t(sub.polygonVertices.size());
                sub.polygonVertices.insert(sub.polygonVertices.end(), from, from + p.nVertices);
                ref.index = Append(sub.polygons, p);
                break;
            }
            case PrimKind::kCone: ref.index = Append(sub.cones, scene.cones[ref.index]); break;
        }
        ref.material = 0;
        sub.prims.push_back(ref);
        sub.primBounds.push_back(scene.primBounds[id]);
        if (ref.flags & kDegenerate) {
            ++sub.nDegenerate;
        } else {
            sub.bounds.Extend(scene.primBounds[id]);
        }
    }
    return sub;
}

SetOctree::SetOctree(const Scene& scene, const SetOptions& options, const OctreeOptions& octree)
    : scene_(scene), octree_(scene, octree) {
    // Every leaf's SET on the whole scene's scale: an eye ray is as far from a small leaf as
    // from the scene, and on the leaf's own scale its tolerance would outgrow the bricks'
    // margin (such rays take the slice walk, built on first use: 40x slower on a 1 M terrain).
    SetOptions set = options;
    const Vec3 e = scene.bounds.Empty() ? Vec3(0.0f) : scene.bounds.Extent();
    set.minScale = std::max(set.minScale, std::max(e.x, std::max(e.y, e.z)));
    // --brick-grid auto builds both grids and traces a sample through each: per leaf, that
    // was most of the build. A leaf is a small part of the scene: the coarse grid.
    if (set.brickGrid == BrickGrid::kAuto) set.brickGrid = BrickGrid::kCoarse;
    leafOfNode_.assign(octree_.NumNodes(), -1);
    std::vector<uint32_t> leavesOf(scene.NumPrims(), 0);
    octree_.ForEachLeaf([&](uint32_t, int, const uint32_t* ids, uint32_t count) {
        for (uint32_t k = 0; k < count; ++k) ++leavesOf[ids[k]];
    });
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        if (leavesOf[id] > kSpreadLeaves) spread_.push_back(id);
    }
    // The leaves with objects of their own get a SET each, built on --threads threads (one
    // leaf a thread at a time; a leaf's SET is the same whichever thread builds it).
    std::vector<uint32_t> depthOf;
    octree_.ForEachLeaf([&](uint32_t node, int depth, const uint32_t* all, uint32_t nAll) {
        if (levels_.size() <= size_t(depth)) levels_.resize(size_t(depth) + 1);
        Level& level = levels_[size_t(depth)];
        ++level.leaves;
        level.blankLeaves += nAll == 0;
        auto leaf = std::make_unique<Leaf>();
        for (uint32_t k = 0; k < nAll; ++k) {
            if (leavesOf[all[k]] <= kSpreadLeaves) leaf->sceneIds.push_back(all[k]);  // id order
        }
        if (leaf->sceneIds.empty()) return;  // blank, or only spread objects: no SET
        leafOfNode_[node] = int32_t(leaves_.size());
        leaves_.push_back(std::move(leaf));
        depthOf.push_back(uint32_t(depth));
    });
    set.buildThreads = 1;
    std::atomic<size_t> next{0};
    // A leaf's build that fails (out of memory, --max-memory) stops the others and is rethrown
    // here once all threads have stopped, not in a worker, where it would end the process.
    std::mutex failedMutex;
    std::exception_ptr failed;
    auto build = [&] {
        try {
            for (size_t k; (k = next.fetch_add(1)) < leaves_.size();) {
                Leaf& leaf = *leaves_[k];
                leaf.scene = SubScene(scene, leaf.sceneIds.data(), leaf.sceneIds.size());
                leaf.set = std::make_unique<SetTracer>(leaf.scene, set);
            }
        } catch (...) {
            const std::lock_guard<std::mutex> lock(failedMutex);
            if (!failed) failed = std::current_exception();
            next = leaves_.size();
        }
    };
    std::vector<std::thread> workers;
    for (int t = 1; t < std::max(1, options.buildThreads); ++t) workers.emplace_back(build);
    build();
    for (std::thread& w : workers) w.join();
    if (failed) std::rethrow_exception(failed);
    for (size_t k = 0; k < leaves_.size(); ++k) {
        const Leaf& leaf = *leaves_[k];
        Level& level = levels_[depthOf[k]];
        ++level.setLeaves;
        level.references += leaf.sceneIds.size();
        level.setBytes += leaf.set->Bytes() + leaf.sceneIds.size() * sizeof(uint32_t) +
                          leaf.scene.prims.size() * (sizeof(PrimRef) + sizeof(Aabb));
    }
}

template <bool kAnyHit>
bool SetOctree::TestSpread(const Ray& ray, TraceContext& ctx, Hit& best) const {
    bool any = false;
    for (const uint32_t id : spread_) {
        ++ctx.counters.attempted;
        float t;
        if (!IntersectPrimitive(scene_, id, ray, t)) continue;
        ++ctx.counters.testHits;
        any = true;
        if constexpr (kAnyHit) return true;
        if (Closer(t, int32_t(id), best)) best = Hit{t, int32_t(id)};
    }
    return any;
}

Hit SetOctree::Intersect(const Ray& ray, TraceContext& ctx) const {
    Hit best;
    TestSpread<false>(ray, ctx, best);
    // A leaf's SET counts a ray per query; the walk counts this one ray.
    const uint64_t rays = ctx.counters.rays;
    octree_.WalkLeaves<false>(ray, ctx, best, [&](uint32_t node, const Octree::Node&, Hit& b) {
        const int32_t k = leafOfNode_[node];
        if (k < 0) return false;
        const Leaf& leaf = *leaves_[size_t(k)];
        const Hit h = leaf.set->Intersect(ray, ctx);
        if (!h.Valid()) return false;
        const int32_t id = int32_t(leaf.sceneIds[size_t(h.primId)]);
        if (Closer(h.t, id, b)) b = Hit{h.t, id};
        return true;
    });
    ctx.counters.rays = rays + 1;
    return best;
}

bool SetOctree::Occluded(const Ray& ray, TraceContext& ctx) const {
    Hit unused;
    if (TestSpread<true>(ray, ctx, unused)) {
        ++ctx.counters.rays;
        return true;
    }
    const uint64_t rays = ctx.counters.rays;
    const bool any = octree_.WalkLeaves<true>(ray, ctx, unused, [&](uint32_t node, const Octree::Node&, Hit&) {
        const int32_t k = leafOfNode_[node];
        return k >= 0 && leaves_[size_t(k)]->set->Occluded(ray, ctx);
    });
    ctx.counters.rays = rays + 1;
    return any;
}

size_t SetOctree::Bytes() const {
    size_t bytes = octree_.Bytes() + (leafOfNode_.size() + spread_.size()) * sizeof(int32_t);
    for (const Level& level : levels_) bytes += level.setBytes;
    return bytes;
}

}  // namespace setmpi
