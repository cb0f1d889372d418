#include "support/set_test_rays.h"

#include <algorithm>
#include <cmath>

#include "support/random_scenes.h"

namespace setmpi::testutil {
namespace {

DVec3 InBox(Rng& rng, const Aabb& b) {
    return DVec3(rng.Uniform(b.lo.x, b.hi.x), rng.Uniform(b.lo.y, b.hi.y),
                 rng.Uniform(b.lo.z, b.hi.z));
}

// A float unit direction whose zeroed components keep their sign (+0 or -0).
Vec3 Direction(const DVec3& d, const bool zeroed[3], const bool negZero[3]) {
    Vec3 r = glm::normalize(Vec3(d));
    for (int a = 0; a < 3; ++a) {
        if (zeroed[a]) r[a] = negZero[a] ? -0.0f : 0.0f;
    }
    return r;
}


}  // namespace

std::array<std::vector<float>, 3> SlicePlanes(const SetStructure& set) {
    return {set.Positions(0), set.Positions(1), set.Positions(2)};
}

// The rays RandomRays does not make: origins inside primitives' extents, on the faces, edges
// and corners of extents (on one to three slices at once), on two or three slice planes, on
// the faces of the scene box and of the structure's box, 1e3 scene sizes away, and rays from
// outside through points where three slices meet. Some become axis-parallel or get +-0
// components, some get a finite or a one-point interval.
std::vector<Ray> SpecialRays(const Scene& scene, const SetStructure& set, size_t n,
                             uint64_t seed, uint32_t kinds) {
    Rng rng(seed);
    std::vector<uint32_t> live;
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        if (!(scene.prims[id].flags & kDegenerate)) live.push_back(id);
    }
    std::vector<Ray> rays;
    if (live.empty()) return rays;
    std::vector<uint32_t> kindList;
    for (uint32_t k = 0; k < 6; ++k) {
        if (kinds & (1u << k)) kindList.push_back(k);
    }
    const Aabb box = scene.bounds;
    const Aabb setBox = set.Box();
    const DVec3 centre = 0.5 * (DVec3(box.lo) + DVec3(box.hi));
    const DVec3 extent = DVec3(box.hi) - DVec3(box.lo);
    const double size = std::max({extent.x, extent.y, extent.z, 1e-30});
    const double diagonal = std::max(glm::length(extent), 1e-30);
    auto randomId = [&] { return live[rng.Below(live.size())]; };
    auto slicePosition = [&](int a) {
        const std::vector<float>& p = set.Positions(a);
        return double(p[rng.Below(p.size())]);
    };

    rays.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        DVec3 origin, target = InBox(rng, scene.primBounds[randomId()]);
        bool aimed = true;
        bool keepOrigin = false;  // the origin's exact coordinates are the point of the ray
        switch (kindList[rng.Below(kindList.size())]) {
            case 0: {  // inside an extent (or a primitive's box)
                const uint32_t id = randomId();
                origin = InBox(rng, rng.Chance(0.5) ? set.ExtentOf(id) : scene.primBounds[id]);
                aimed = rng.Chance(0.6);
                break;
            }
            case 1: {  // on the faces, edges and corners of an extent: on its slices
                const Aabb x = set.ExtentOf(randomId());
                for (int a = 0; a < 3; ++a) {
                    origin[a] = rng.Chance(0.7) ? (rng.Chance(0.5) ? x.lo[a] : x.hi[a])
                                                : rng.Uniform(x.lo[a], x.hi[a]);
                }
                keepOrigin = true;
                aimed = rng.Chance(0.7);
                break;
            }
            case 2: {  // on two or three slice planes
                origin = InBox(rng, box);
                const int skip = rng.Chance(0.5) ? int(rng.Below(3)) : -1;
                for (int a = 0; a < 3; ++a) {
                    if (a != skip) origin[a] = slicePosition(a);
                }
                keepOrigin = true;
                aimed = rng.Chance(0.7);
                break;
            }
            case 3: {  // on a face, edge or corner of the scene box or the structure's box
                const Aabb& b = rng.Chance(0.5) ? box : setBox;
                origin = InBox(rng, b);
                const int nOnFace = 1 + int(rng.Below(3));
                const int first = int(rng.Below(3));
                for (int k = 0; k < nOnFace; ++k) {
                    const int a = (first + k) % 3;
                    origin[a] = rng.Chance(0.5) ? b.lo[a] : b.hi[a];
                }
                keepOrigin = true;
                aimed = rng.Chance(0.6);
                break;
            }
            case 4:  // far away
                origin = centre + 1e3 * size * rng.UnitVector();
                break;
            default:  // from outside through a point on three slices
                origin = centre + 1.5 * diagonal * rng.UnitVector();
                target = DVec3(slicePosition(0), slicePosition(1), slicePosition(2));
                break;
        }
        DVec3 dir = aimed ? target - origin : rng.UnitVector();
        bool zeroed[3] = {false, false, false}, negZero[3] = {false, false, false};
        const double shape = rng.Uniform();
        if (shape < 0.24) {
            const int a = int(rng.Below(3));
            if (shape < 0.12) {  // axis-parallel
                const double s = dir[a] >= 0.0 ? 1.0 : -1.0;
                dir = DVec3(0.0);
                dir[a] = s;
                for (int b = 0; b < 3; ++b) zeroed[b] = b != a;
            } else {  // one or two zero components
                zeroed[a] = true;
                if (rng.Chance(0.3)) zeroed[(a + 1 + rng.Below(2)) % 3] = true;
                for (int b = 0; b < 3; ++b) {
                    if (zeroed[b]) dir[b] = 0.0;
                }
            }
            for (int b = 0; b < 3; ++b) {
                if (!zeroed[b]) continue;
                negZero[b] = rng.Chance(0.5);
                // Still through the target, unless the origin's plane is what is tested.
                if (aimed && !(keepOrigin && rng.Chance(0.5))) origin[b] = target[b];
            }
        }
        if (glm::length(dir) == 0.0) {
            const int b = zeroed[2] ? (zeroed[1] ? 0 : 1) : 2;
            zeroed[b] = false;
            dir[b] = 1.0;
        }
        Ray ray;
        ray.origin = Vec3(origin);
        ray.dir = Direction(dir, zeroed, negZero);
        const double u = rng.Uniform();
        const double reach = glm::length(DVec3(ray.origin) - centre) + diagonal;
        if (u < 0.12) {
            const float t0 = float(rng.Uniform(0.0, 0.7) * reach);
            ray.t = Interval{t0, t0 + float(rng.Uniform(0.0, 0.6) * reach)};
        } else if (u < 0.15) {
            const float t0 = float(rng.Uniform(0.0, 1.0) * reach);
            ray.t = Interval{t0, t0};
        }
        rays.push_back(ray);
    }
    return rays;
}

// Half RandomRays (with the structure's slice positions as its planes), half SpecialRays.
std::vector<Ray> MixedRays(const Scene& scene, size_t n, uint64_t seed) {
    SetOptions one;  // the slice positions do not depend on the cells
    one.walk = SetWalk::kSlices;
    const SetStructure set(scene, one);
    RandomRayOptions ro;
    ro.seed = seed;
    ro.planes = SlicePlanes(set);
    ro.onPlaneFraction = 0.3;
    ro.segmentFraction = 0.15;
    std::vector<Ray> rays = testutil::RandomRays(scene, n - n / 2, ro);
    const std::vector<Ray> special = SpecialRays(scene, set, n / 2, seed ^ 0x5e7);
    rays.insert(rays.end(), special.begin(), special.end());
    return rays;
}


std::vector<LayoutCase> SpreadAndClustered(size_t nPrims, uint64_t seed, size_t nRays) {
    std::vector<LayoutCase> cases;
    for (const Layout layout : {Layout::kSpread, Layout::kClustered}) {
        RandomSceneOptions so;
        so.nPrims = nPrims;
        so.seed = seed + (layout == Layout::kClustered);
        so.layout = layout;
        so.degenerateFraction = 0.03;
        LayoutCase c{RandomScene(so), {}, {}};
        c.rays = MixedRays(c.scene, nRays, so.seed);
        c.brute = BruteForceAnswers(c.scene, c.rays);
        cases.push_back(std::move(c));
    }
    return cases;
}

}  // namespace setmpi::testutil
