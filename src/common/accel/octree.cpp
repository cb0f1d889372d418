#include "common/accel/octree.h"
#include "common/accel/octree_walk.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "common/util/errors.h"
#include "common/geometry/primitives.h"

namespace setmpi {
namespace {

float MaxExtent(const Vec3& lo, const Vec3& hi) {
    const Vec3 e = hi - lo;
    return std::max(e.x, std::max(e.y, e.z));
}

// The deepest level a node can reach: a node of level d is split only when d < maxHeight and
// its edge (rootEdge / 2^d, up to rounding: hence the slack) exceeds minVoxelFraction * rootEdge.
int DeepestLevel(const OctreeOptions& o) {
    int d = 0;
    double edge = 1.0;
    while (d < o.maxHeight && edge > double(o.minVoxelFraction) * (1.0 - 1e-5)) {
        ++d;
        edge *= 0.5;
    }
    return d;
}

// The recursion shared by the build and the dry run of EstimateOctreeBytes. Depth first; each
// child's list is filtered from its parent's by box overlap (closed boxes, so an object touching
// a split plane goes to both sides). Object lists stay in id order. With `nodes` null it only
// counts, and gives up once the bytes exceed `limit`.
class Builder {
public:
    using Node = Octree::Node;

    Builder(const Scene& scene, const OctreeOptions& options, float minEdge,
            std::vector<Node>* nodes, std::vector<uint32_t>* ids, size_t limit)
        : scene_(scene), options_(options), minEdge_(minEdge), nodes_(nodes), ids_(ids),
          limit_(limit) {}

    // Builds the subtree of node `node` (already allocated when storing).
    void Build(uint32_t node, const Vec3& lo, const Vec3& hi, const std::vector<uint32_t>& ids,
               int depth) {
        if (over_) return;
        maxDepth_ = std::max(maxDepth_, depth);
        const Vec3 mid = 0.5f * (lo + hi);  // the traversal repeats exactly this arithmetic
        bool split = ids.size() > size_t(options_.bucketSize) && depth < options_.maxHeight &&
                     MaxExtent(lo, hi) > minEdge_;
        for (int a = 0; a < 3; ++a) split = split && lo[a] < mid[a] && mid[a] < hi[a];
        if (!split) {
            refs_ += ids.size();
            if (refs_ >= std::numeric_limits<uint32_t>::max()) {
                if (!nodes_) {
                    over_ = true;
                    return;
                }
                throw RuntimeFailure("octree: more than 2^32 object references");
            }
            if (nodes_) {
                (*nodes_)[node] = Node{uint32_t(ids_->size()), uint32_t(ids.size())};
                ids_->insert(ids_->end(), ids.begin(), ids.end());
            }
            CheckLimit();
            return;
        }
        uint32_t first = 0;
        if (nodes_) {
            first = uint32_t(nodes_->size());
            nodes_->resize(nodes_->size() + 8);
            (*nodes_)[node] = Node{first, Octree::kInternal};
        }
        nNodes_ += 8;
        CheckLimit();
        std::vector<uint32_t> child;
        child.reserve(ids.size());
        for (uint32_t c = 0; c < 8 && !over_; ++c) {
            Aabb box;
            for (int a = 0; a < 3; ++a) {
                const bool upper = (c >> a) & 1u;
                box.lo[a] = upper ? mid[a] : lo[a];
                box.hi[a] = upper ? hi[a] : mid[a];
            }
            child.clear();
            for (uint32_t id : ids) {
                if (scene_.primBounds[id].Overlaps(box)) child.push_back(id);
            }
            Build(first + c, box.lo, box.hi, child, depth + 1);
        }
    }

    size_t Bytes() const { return nNodes_ * sizeof(Node) + refs_ * sizeof(uint32_t); }
    bool Over() const { return over_; }
    int MaxDepth() const { return maxDepth_; }

private:
    void CheckLimit() {
        if (!nodes_ && Bytes() > limit_) over_ = true;
    }

    const Scene& scene_;
    const OctreeOptions& options_;
    const float minEdge_;
    std::vector<Node>* nodes_;
    std::vector<uint32_t>* ids_;
    const size_t limit_;
    size_t nNodes_ = 1;
    size_t refs_ = 0;
    int maxDepth_ = 0;
    bool over_ = false;
};

std::vector<uint32_t> LiveIds(const Scene& scene) {
    std::vector<uint32_t> ids;
    ids.reserve(scene.NumPrims());
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        if (!(scene.prims[id].flags & kDegenerate)) ids.push_back(id);
    }
    return ids;
}

void CheckOptions(const OctreeOptions& options) {
    if (options.maxHeight < 0 || options.maxHeight > kMaxOctreeHeight) {
        throw UsageError("octree height must be in 0.." + std::to_string(kMaxOctreeHeight) +
                         ", got " + std::to_string(options.maxHeight));
    }
    if (options.bucketSize < 0) {
        throw UsageError("octree bucket size must be >= 0, got " +
                         std::to_string(options.bucketSize));
    }
    if (!(options.minVoxelFraction >= 0.0f)) {
        throw UsageError("octree minimum voxel fraction must be >= 0");
    }
}

// The closed-form bound of EstimateOctreeBytes (accel/octree.h).
double ClosedFormBytes(const Scene& scene, const OctreeOptions& options, const Aabb& root) {
    const int deepest = DeepestLevel(options);
    const double rootEdge = MaxExtent(root.lo, root.hi);
    // cells[d]: sum over objects of the level-d cells their boxes can overlap.
    std::vector<double> cells(deepest + 1, 0.0);
    for (size_t id = 0; id < scene.NumPrims(); ++id) {
        if (scene.prims[id].flags & kDegenerate) continue;
        const Vec3 ext = scene.primBounds[id].Extent();
        double perAxis = 1.0;  // 2^d
        double edge = rootEdge;
        for (int d = 0; d <= deepest; ++d) {
            double product = 1.0;
            for (int a = 0; a < 3; ++a) {
                // The slack covers midpoints that rounding moved off the exact grid.
                const double k = edge > 0.0 ? std::floor(ext[a] / edge * (1.0 + 1e-5)) + 2.0
                                            : perAxis;
                product *= std::min(perAxis, k);
            }
            cells[d] += product;
            perAxis *= 2.0;
            edge *= 0.5;
        }
    }
    const double bucket = double(options.bucketSize) + 1.0;
    double nodes = 1.0, internalAbove = 1.0;  // internalAbove: nodes of level d
    for (int d = 0; d < deepest; ++d) {
        const double internal = std::min(internalAbove, std::floor(cells[d] / bucket));
        nodes += 8.0 * internal;
        internalAbove = 8.0 * internal;
    }
    return 8.0 * nodes + 4.0 * cells[deepest];
}

}  // namespace

Aabb OctreeRootBox(const Aabb& b) {
    if (b.Empty()) return b;
    const Vec3 c = b.Center();
    const float h = 0.5f * MaxExtent(b.lo, b.hi);
    Aabb r;
    r.lo = glm::min(c - Vec3(h), b.lo);
    r.hi = glm::max(c + Vec3(h), b.hi);
    return r;
}

Octree::Octree(const Scene& scene, const OctreeOptions& options)
    : scene_(scene), options_(options) {
    CheckOptions(options);
    const auto start = std::chrono::steady_clock::now();
    const std::vector<uint32_t> all = LiveIds(scene);
    root_ = OctreeRootBox(scene.bounds);
    if (!all.empty() && !root_.Empty()) {
        const float minEdge = options.minVoxelFraction * MaxExtent(root_.lo, root_.hi);
        Builder builder(scene, options, minEdge, &nodes_, &ids_, SIZE_MAX);
        nodes_.emplace_back();
        builder.Build(0, root_.lo, root_.hi, all, 0);
        stats_.maxDepth = builder.MaxDepth();
    }
    nodes_.shrink_to_fit();
    ids_.shrink_to_fit();

    stats_.nodes = nodes_.size();
    stats_.refs = ids_.size();
    for (const Node& n : nodes_) {
        if (n.count != kInternal) {
            ++stats_.leaves;
            stats_.emptyLeaves += (n.count == 0);
        }
    }
    stats_.buildSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

size_t Octree::Bytes() const {
    return nodes_.size() * sizeof(Node) + ids_.size() * sizeof(uint32_t);
}

Hit Octree::Intersect(const Ray& ray, TraceContext& ctx) const {
    Hit best;
    Traverse<false>(ray, ctx, best);
    return best;
}

bool Octree::Occluded(const Ray& ray, TraceContext& ctx) const {
    Hit unused;
    return Traverse<true>(ray, ctx, unused);
}

template <bool kAnyHit>
bool Octree::Traverse(const Ray& ray, TraceContext& ctx, Hit& best) const {
    if (ctx.mailbox.size() < scene_.NumPrims()) ctx.mailbox.resize(scene_.NumPrims(), 0u);
    ctx.NextRay();
    uint32_t* const mailbox = ctx.mailbox.data();
    const uint32_t stamp = ctx.stamp;
    uint64_t attempted = 0, avoided = 0, testHits = 0;
    const bool found = WalkLeaves<kAnyHit>(ray, ctx, best, [&](uint32_t, const Node& leaf, Hit& b) {
        bool any = false;
        const uint32_t* ids = ids_.data() + leaf.first;
        for (uint32_t k = 0; k < leaf.count; ++k) {
            const uint32_t id = ids[k];
            if (mailbox[id] == stamp) {
                ++avoided;
                continue;
            }
            mailbox[id] = stamp;
            ++attempted;
            float th;
            if (IntersectPrimitive(scene_, id, ray, th)) {
                ++testHits;
                any = true;
                if constexpr (kAnyHit) break;
                if (Closer(th, int32_t(id), b)) b = Hit{th, int32_t(id)};
            }
        }
        return any;
    });
    ctx.counters.attempted += attempted;
    ctx.counters.avoided += avoided;
    ctx.counters.testHits += testHits;
    return found;
}

size_t EstimateOctreeBytes(const Scene& scene, const OctreeOptions& options, size_t limit) {
    CheckOptions(options);
    const Aabb root = OctreeRootBox(scene.bounds);
    const std::vector<uint32_t> all = LiveIds(scene);
    if (all.empty() || root.Empty()) return 0;
    const double closed = ClosedFormBytes(scene, options, root);
    if (limit == SIZE_MAX || closed <= double(limit)) {
        return closed < double(SIZE_MAX) ? size_t(closed) : SIZE_MAX;
    }
    const float minEdge = options.minVoxelFraction * MaxExtent(root.lo, root.hi);
    Builder dryRun(scene, options, minEdge, nullptr, nullptr, limit);
    dryRun.Build(0, root.lo, root.hi, all, 0);
    if (dryRun.Over()) return limit + 1;
    return dryRun.Bytes();
}

}  // namespace setmpi
