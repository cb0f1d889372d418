// The octree's walk from leaf to leaf (octree.h), apart from the tree so that what tests a
// leaf is the caller's: the octree's own object lists (Octree::Traverse), or a SET built over a
// leaf's objects (set/set_octree.h, dissertation 8.4).
#pragma once

#include <algorithm>
#include <cmath>

#include "common/accel/octree.h"

namespace setmpi {

// The ray as the traversal sees it. An axis is active when its direction component is nonzero
// and its reciprocal finite; +-0 and subnormal components count as parallel (their displacement
// over any t in the scene is below a float step of the coordinate).
struct RayPrep {
    Vec3 o;
    Vec3 inv;
    int sign[3];  // +1, -1, or 0 for an inactive axis
};

inline RayPrep Prepare(const Ray& ray) {
    RayPrep r;
    r.o = ray.origin;
    for (int a = 0; a < 3; ++a) {
        const float d = ray.dir[a];
        const float inv = 1.0f / d;
        if (d != 0.0f && std::isfinite(inv)) {
            r.sign[a] = d > 0.0f ? 1 : -1;
            r.inv[a] = inv;
        } else {
            r.sign[a] = 0;
            r.inv[a] = 0.0f;
        }
    }
    return r;
}

// Point location in t-space (Glassner 1984), exact without epsilons. A split plane m on an
// active axis a is crossed at tm = (m - o[a]) * inv[a], and the ray at parameter t is on the
// upper side iff t >= tm (dir > 0) or t < tm (dir < 0); on an inactive axis iff o[a] >= m. The
// t-interval of a leaf is therefore [start, tExit) with tExit = min over active axes of the
// far face's tm, computed with the same expression from the same float (the far face is an
// ancestor's split value, or a root face), so the descent at t = tExit lands in the next leaf.
// The test of a leaf keeps in `best` the nearest hit of the leaf's objects on the whole ray
// (an object may also be in an earlier leaf, its hit beyond that leaf); the walk stops once
// best.t < tExit: every later leaf starts at or after tExit, and a tie at exactly tExit may
// still go to a lower id there.
template <bool kAnyHit, typename LeafTest>
bool Octree::WalkLeaves(const Ray& ray, TraceContext& ctx, Hit& best, LeafTest&& test) const {
    ++ctx.counters.rays;
    if (nodes_.empty()) return false;
    const RayPrep r = Prepare(ray);

    float t = ray.t.min;
    float rootExit = kInf;
    for (int a = 0; a < 3; ++a) {
        if (r.sign[a] == 0) {
            if (!(r.o[a] >= root_.lo[a] && r.o[a] <= root_.hi[a])) return false;
            continue;
        }
        const float nearFace = r.sign[a] > 0 ? root_.lo[a] : root_.hi[a];
        const float farFace = r.sign[a] > 0 ? root_.hi[a] : root_.lo[a];
        t = std::max(t, (nearFace - r.o[a]) * r.inv[a]);
        rootExit = std::min(rootExit, (farFace - r.o[a]) * r.inv[a]);
    }
    if (!(t <= rootExit && t <= ray.t.max)) return false;

    uint64_t steps = 0;
    bool found = false;
    uint32_t previous = UINT32_MAX;
    for (;;) {
        // Descend from the root to the leaf holding the ray at t.
        Vec3 lo = root_.lo, hi = root_.hi;
        uint32_t n = 0;
        while (nodes_[n].count == kInternal) {
            uint32_t octant = 0;
            for (int a = 0; a < 3; ++a) {
                const float m = 0.5f * (lo[a] + hi[a]);
                bool upper;
                if (r.sign[a] > 0) {
                    upper = t >= (m - r.o[a]) * r.inv[a];
                } else if (r.sign[a] < 0) {
                    upper = t < (m - r.o[a]) * r.inv[a];
                } else {
                    upper = r.o[a] >= m;
                }
                if (upper) {
                    octant |= 1u << a;
                    lo[a] = m;
                } else {
                    hi[a] = m;
                }
            }
            n = nodes_[n].first + octant;
        }
        if (n == previous) break;  // cannot happen (tExit > t below); never loop forever
        previous = n;
        ++steps;

        if (test(n, nodes_[n], best)) {
            found = true;
            if constexpr (kAnyHit) break;
        }

        float tExit = kInf;
        for (int a = 0; a < 3; ++a) {
            if (r.sign[a] > 0) {
                tExit = std::min(tExit, (hi[a] - r.o[a]) * r.inv[a]);
            } else if (r.sign[a] < 0) {
                tExit = std::min(tExit, (lo[a] - r.o[a]) * r.inv[a]);
            }
        }
        if (best.t < tExit || tExit > ray.t.max || tExit >= rootExit || !(tExit > t)) break;
        t = tExit;
    }
    ctx.counters.steps += steps;
    return found;
}

template <typename F>
void Octree::ForEachLeaf(F&& f) const {
    if (nodes_.empty()) return;
    struct Item {
        uint32_t node;
        int depth;
    };
    std::vector<Item> stack{{0, 0}};
    while (!stack.empty()) {
        const Item it = stack.back();
        stack.pop_back();
        const Node& node = nodes_[it.node];
        if (node.count == kInternal) {
            for (uint32_t c = 8; c-- > 0;) stack.push_back({node.first + c, it.depth + 1});
        } else {
            f(it.node, it.depth, ids_.data() + node.first, node.count);
        }
    }
}

}  // namespace setmpi
