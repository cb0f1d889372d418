#include "support/random_scenes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include "common/accel/classical.h"
#include "common/render/camera.h"

namespace setmpi::testutil {
namespace {

constexpr double kPi = std::numbers::pi;

class SceneMaker {
public:
    explicit SceneMaker(const RandomSceneOptions& o) : o_(o), rng_(o.seed) {
        desc_.path = "random(seed=" + std::to_string(o.seed) + ")";
        desc_.hasView = true;
        desc_.camera.from = o.center + DVec3(0.3 * o.extent, 0.2 * o.extent, 3.0 * o.extent);
        desc_.camera.at = o.center;
        desc_.camera.up = DVec3(0, 1, 0);
        desc_.camera.angleDeg = 45.0;
        desc_.lights.push_back(LightDesc{o.center + DVec3(0, 4 * o.extent, 4 * o.extent)});
        desc_.materials.push_back(Material{});
        Material glass;
        glass.transmittance = 0.5f;
        glass.ior = 1.5f;
        desc_.materials.push_back(glass);
        for (int c = 0; c < std::max(1, o.nClusters); ++c) {
            clusters_.push_back(RandomPoint());
        }
    }

    SceneDesc Make() {
        const KindWeights& w = o_.kinds;
        const double weights[5] = {w.spheres, w.triangles, w.convexPolygons, w.concavePolygons,
                                   w.cones};
        double total = 0.0;
        for (double x : weights) total += std::max(0.0, x);
        while (desc_.prims.size() < o_.nPrims) {
            if (!desc_.prims.empty() && rng_.Chance(o_.duplicateFraction)) {
                Duplicate(desc_.prims[rng_.Below(desc_.prims.size())]);
                continue;
            }
            double pick = rng_.Uniform() * total;
            int kind = 0;
            while (kind < 4 && pick >= std::max(0.0, weights[kind])) {
                pick -= std::max(0.0, weights[kind]);
                ++kind;
            }
            if (total <= 0.0) kind = 0;
            const bool degenerate = rng_.Chance(o_.degenerateFraction);
            switch (kind) {
                case 0: AddSphere(degenerate); break;
                case 1: AddTriangle(degenerate); break;
                case 2: AddPolygon(false, degenerate); break;
                case 3: AddPolygon(true, degenerate); break;
                default: AddCone(degenerate); break;
            }
        }
        desc_.prims.resize(o_.nPrims);  // a quad pair may overshoot by one
        return desc_;
    }

private:
    DVec3 RandomPoint() {
        return o_.center + DVec3(rng_.Uniform(-1, 1), rng_.Uniform(-1, 1), rng_.Uniform(-1, 1)) *
                               o_.extent;
    }
    DVec3 Centre() {
        if (o_.layout == Layout::kSpread) return RandomPoint();
        const DVec3& c = clusters_[rng_.Below(clusters_.size())];
        const double s = o_.clusterSigma * o_.extent;
        return c + s * DVec3(rng_.Gaussian(), rng_.Gaussian(), rng_.Gaussian());
    }
    double Size() {
        const double lo = std::log(o_.minSize), hi = std::log(std::max(o_.minSize, o_.maxSize));
        return std::exp(rng_.Uniform(lo, hi)) * o_.extent;
    }
    // A point on the grid of extent/16 around the scene centre.
    DVec3 Snap(const DVec3& p) const {
        const double step = o_.extent / 16.0;
        return o_.center + glm::round((p - o_.center) / step) * step;
    }
    uint32_t MaterialIndex() { return rng_.Chance(o_.transmitterFraction) ? 1u : 0u; }
    void Push(PrimKind kind, uint32_t index) {
        desc_.prims.push_back(PrimDesc{kind, index, MaterialIndex(), int(desc_.prims.size()) + 1});
    }

    void AddSphere(bool degenerate) {
        SphereDesc s;
        s.center = Centre();
        s.radius = degenerate ? 0.0 : Size();
        if (rng_.Chance(o_.insideVisibleFraction)) s.radius = -s.radius;
        desc_.spheres.push_back(s);
        Push(PrimKind::kSphere, uint32_t(desc_.spheres.size() - 1));
    }

    void AddPolygonDesc(std::vector<DVec3> v) {
        if (rng_.Chance(0.5)) std::reverse(v.begin(), v.end());  // either side may face us
        PolygonDesc p;
        p.vertices = std::move(v);
        desc_.polygons.push_back(std::move(p));
        const PrimKind kind =
            desc_.polygons.back().vertices.size() == 3 ? PrimKind::kTriangle : PrimKind::kPolygon;
        Push(kind, uint32_t(desc_.polygons.size() - 1));
    }

    void AddTriangle(bool degenerate) {
        const DVec3 c = Centre();
        const double s = Size();
        if (degenerate) {
            const DVec3 d = rng_.UnitVector() * s;
            AddPolygonDesc({c - d, c + 0.25 * d, c + d});  // collinear
            return;
        }
        DVec3 a, b, e;
        if (rng_.Chance(o_.axisAlignedFraction)) {
            // A right triangle in a coordinate plane, snapped to the grid.
            const int axis = int(rng_.Below(3));
            const double step = o_.extent / 16.0;
            const DVec3 p = Snap(c);
            DVec3 du(0.0), dv(0.0);
            du[(axis + 1) % 3] = step * double(1 + rng_.Below(2));
            dv[(axis + 2) % 3] = step * double(1 + rng_.Below(2));
            a = p;
            b = p + du;
            e = p + dv;
            if (rng_.Chance(o_.quadPairFraction)) {
                AddPolygonDesc({a, b, e});
                AddPolygonDesc({b, p + du + dv, e});
                return;
            }
        } else {
            a = c + s * rng_.UnitVector();
            b = c + s * rng_.UnitVector();
            e = c + s * rng_.UnitVector();
            if (rng_.Chance(o_.quadPairFraction)) {
                // The second triangle shares edge b-e, on the far side of it from a.
                const DVec3 f = b + e - a + 0.2 * s * rng_.UnitVector();
                AddPolygonDesc({a, b, e});
                AddPolygonDesc({e, b, f});
                return;
            }
        }
        AddPolygonDesc({a, b, e});
    }

    void AddPolygon(bool concave, bool degenerate) {
        const DVec3 c = Centre();
        const double s = Size();
        const bool aligned = rng_.Chance(o_.axisAlignedFraction);
        DVec3 n = rng_.UnitVector();
        DVec3 centre = c;
        if (aligned) {
            n = DVec3(0.0);
            n[rng_.Below(3)] = 1.0;
            centre = Snap(c);
        }
        DVec3 u, v;
        Basis(n, u, v);
        const int nv = concave ? 4 + 2 * int(rng_.Below(5)) : 4 + int(rng_.Below(6));
        std::vector<double> angles(nv);
        if (concave) {
            for (int i = 0; i < nv; ++i) angles[i] = 2 * kPi * (i + rng_.Uniform(0.1, 0.9)) / nv;
        } else {
            for (double& a : angles) a = rng_.Uniform(0, 2 * kPi);
            std::sort(angles.begin(), angles.end());
        }
        std::vector<DVec3> verts;
        for (int i = 0; i < nv; ++i) {
            // Concave: a star, alternating long and short spokes.
            const double r = concave && (i & 1) ? s * rng_.Uniform(0.15, 0.6) : s;
            verts.push_back(centre + r * (std::cos(angles[i]) * u + std::sin(angles[i]) * v));
        }
        if (degenerate) {
            for (int i = 0; i < nv; ++i) verts[i] = centre + (s * i / nv) * u;  // collinear
        }
        AddPolygonDesc(std::move(verts));
    }

    void AddCone(bool degenerate) {
        ConeDesc c;
        c.base = Centre();
        const double h = Size();
        DVec3 axis = rng_.UnitVector();
        if (rng_.Chance(o_.axisAlignedFraction)) {
            axis = DVec3(0.0);
            axis[rng_.Below(3)] = rng_.Chance(0.5) ? 1.0 : -1.0;
            c.base = Snap(c.base);
        }
        c.apex = degenerate ? c.base : c.base + h * axis;
        const double shape = rng_.Uniform();
        c.baseRadius = h * rng_.Uniform(0.1, 0.6);
        if (shape < 0.3) {
            c.apexRadius = c.baseRadius;  // cylinder
        } else if (shape < 0.6) {
            c.apexRadius = 0.0;  // pointed cone
        } else {
            c.apexRadius = h * rng_.Uniform(0.0, 0.6);
        }
        if (rng_.Chance(o_.insideVisibleFraction)) {
            c.baseRadius = -c.baseRadius;
            c.apexRadius = -std::max(c.apexRadius, 1e-3 * h);
        }
        desc_.cones.push_back(c);
        Push(PrimKind::kCone, uint32_t(desc_.cones.size() - 1));
    }

    void Duplicate(const PrimDesc& p) {
        switch (p.kind) {
            case PrimKind::kSphere:
                desc_.spheres.push_back(desc_.spheres[p.index]);
                desc_.prims.push_back(PrimDesc{p.kind, uint32_t(desc_.spheres.size() - 1),
                                               p.material, int(desc_.prims.size()) + 1});
                break;
            case PrimKind::kTriangle:
            case PrimKind::kPolygon:
                desc_.polygons.push_back(desc_.polygons[p.index]);
                desc_.prims.push_back(PrimDesc{p.kind, uint32_t(desc_.polygons.size() - 1),
                                               p.material, int(desc_.prims.size()) + 1});
                break;
            case PrimKind::kCone:
                desc_.cones.push_back(desc_.cones[p.index]);
                desc_.prims.push_back(PrimDesc{p.kind, uint32_t(desc_.cones.size() - 1),
                                               p.material, int(desc_.prims.size()) + 1});
                break;
        }
    }

    const RandomSceneOptions& o_;
    Rng rng_;
    SceneDesc desc_;
    std::vector<DVec3> clusters_;
};

// The sign-preserving normalisation of a direction whose zeroed components must stay +-0.
Vec3 Normalised(const DVec3& d, const bool zeroed[3], const bool negZero[3]) {
    Vec3 r = glm::normalize(Vec3(d));
    for (int a = 0; a < 3; ++a) {
        if (zeroed[a]) r[a] = negZero[a] ? -0.0f : 0.0f;
    }
    return r;
}

std::string Hex(float x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a", double(x));
    return buf;
}

}  // namespace

KindWeights KindWeights::Only(PrimKind kind) {
    KindWeights w{0.0, 0.0, 0.0, 0.0, 0.0};
    switch (kind) {
        case PrimKind::kSphere: w.spheres = 1.0; break;
        case PrimKind::kTriangle: w.triangles = 1.0; break;
        case PrimKind::kPolygon: w.convexPolygons = w.concavePolygons = 1.0; break;
        case PrimKind::kCone: w.cones = 1.0; break;
    }
    return w;
}

double Rng::Gaussian() {
    // Box-Muller; 1 - u keeps the logarithm finite.
    const double u = 1.0 - Uniform(), v = Uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * kPi * v);
}

DVec3 Rng::InBall() {
    for (;;) {
        const DVec3 v(Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1));
        if (glm::dot(v, v) <= 1.0) return v;
    }
}

void Basis(const DVec3& n, DVec3& u, DVec3& v) {
    const DVec3 helper = std::abs(n.x) < 0.9 ? DVec3(1, 0, 0) : DVec3(0, 1, 0);
    u = glm::normalize(glm::cross(n, helper));
    v = glm::cross(n, u);
}

DVec3 Rng::UnitVector() {
    const double z = Uniform(-1, 1), phi = Uniform(0, 2 * kPi);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    return DVec3(s * std::cos(phi), s * std::sin(phi), z);
}

SceneDesc RandomSceneDesc(const RandomSceneOptions& options) {
    return SceneMaker(options).Make();
}

Scene RandomScene(const RandomSceneOptions& options, const BuildOptions& build) {
    return BuildScene(RandomSceneDesc(options), build);
}

std::vector<Ray> RandomRays(const Scene& scene, size_t n, const RandomRayOptions& o) {
    Rng rng(o.seed);
    std::vector<uint32_t> live;
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        if (!(scene.prims[id].flags & kDegenerate)) live.push_back(id);
    }
    Aabb box = scene.bounds;
    if (box.Empty()) box = Aabb{Vec3(-1.0f), Vec3(1.0f)};
    const DVec3 lo(box.lo), hi(box.hi);
    const DVec3 centre = 0.5 * (lo + hi);
    const double radius = o.outsideDiagonals * std::max(glm::length(hi - lo), 1e-6);
    auto inBox = [&](const Aabb& b) {
        return DVec3(rng.Uniform(b.lo.x, b.hi.x), rng.Uniform(b.lo.y, b.hi.y),
                     rng.Uniform(b.lo.z, b.hi.z));
    };

    std::vector<Ray> rays;
    rays.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        // The aimed point, and the ray's direction before zeroing.
        const bool aimed = !live.empty() && rng.Chance(o.aimedFraction);
        const DVec3 target = aimed ? inBox(scene.primBounds[live[rng.Below(live.size())]])
                                   : inBox(box);
        DVec3 origin;
        const double u = rng.Uniform();
        if (u < o.insideFraction) {
            origin = inBox(box);
        } else {
            origin = centre + radius * rng.UnitVector();
        }
        DVec3 dir = aimed ? target - origin : rng.UnitVector();
        if (glm::length(dir) == 0.0) dir = DVec3(0, 0, 1);

        bool zeroed[3] = {false, false, false}, negZero[3] = {false, false, false};
        const double shape = rng.Uniform();
        if (shape < o.axisParallelFraction) {
            const int a = int(rng.Below(3));
            const double s = aimed ? (target[a] >= origin[a] ? 1.0 : -1.0)
                                   : (rng.Chance(0.5) ? 1.0 : -1.0);
            dir = DVec3(0.0);
            dir[a] = s;
            for (int b = 0; b < 3; ++b) zeroed[b] = b != a;
        } else if (shape < o.axisParallelFraction + o.zeroComponentFraction) {
            const int a = int(rng.Below(3));
            zeroed[a] = true;
            if (rng.Chance(0.3)) zeroed[(a + 1 + rng.Below(2)) % 3] = true;
            for (int b = 0; b < 3; ++b) {
                if (zeroed[b]) dir[b] = 0.0;
            }
            if (glm::length(dir) == 0.0) {
                const int b = (a + 1) % 3;
                zeroed[b] = false;
                dir[b] = 1.0;
            }
        }
        // A zero component keeps the ray in one plane: put the origin in the target's.
        for (int b = 0; b < 3; ++b) {
            if (zeroed[b]) {
                negZero[b] = rng.Chance(o.negativeZeroShare);
                origin[b] = target[b];
            }
        }
        // On-plane origins: one coordinate exactly on a box face or a given plane.
        if (rng.Chance(o.onPlaneFraction)) {
            int a = int(rng.Below(3));
            for (int b = 0; b < 3; ++b) {
                if (zeroed[b] && rng.Chance(0.5)) a = b;  // then the ray runs in the plane
            }
            const bool usePlanes = !o.planes[a].empty() && (live.empty() || rng.Chance(0.5));
            if (usePlanes) {
                origin[a] = o.planes[a][rng.Below(o.planes[a].size())];
            } else if (!live.empty()) {
                const Aabb& b = scene.primBounds[live[rng.Below(live.size())]];
                origin[a] = rng.Chance(0.5) ? b.lo[a] : b.hi[a];
            }
            if (aimed && !zeroed[a]) dir = target - origin;
            if (glm::length(dir) == 0.0) dir[(a + 1) % 3] = 1.0;
        }

        Ray ray;
        ray.origin = Vec3(origin);
        ray.dir = Normalised(dir, zeroed, negZero);
        if (rng.Chance(o.segmentFraction)) {
            const double reach = 2.0 * radius;
            const float t0 = float(rng.Uniform(0.0, 0.5) * reach);
            ray.t = Interval{t0, t0 + float(rng.Uniform(0.0, 1.0) * reach)};
        }
        rays.push_back(ray);
    }
    return rays;
}

std::vector<Ray> PrimaryRays(const Scene& scene, int width, int height) {
    const Camera camera(scene.camera, scene.origin);
    std::vector<Ray> rays;
    rays.reserve(size_t(width) * size_t(height));
    for (int j = 0; j < height; ++j) {
        for (int i = 0; i < width; ++i) rays.push_back(camera.PixelRay(i, j, width, height));
    }
    return rays;
}

std::vector<Hit> TraceNearest(const Accelerator& accel, const std::vector<Ray>& rays,
                              TraceContext& ctx) {
    std::vector<Hit> hits;
    hits.reserve(rays.size());
    for (const Ray& r : rays) hits.push_back(accel.Intersect(r, ctx));
    return hits;
}

std::vector<char> TraceOccluded(const Accelerator& accel, const std::vector<Ray>& rays,
                                TraceContext& ctx) {
    std::vector<char> out;
    out.reserve(rays.size());
    for (const Ray& r : rays) out.push_back(accel.Occluded(r, ctx) ? 1 : 0);
    return out;
}

BruteAnswers BruteForceAnswers(const Scene& scene, const std::vector<Ray>& rays) {
    const Classical reference(scene);
    TraceContext ctx(scene.NumPrims());
    BruteAnswers a;
    a.nearest = TraceNearest(reference, rays, ctx);
    a.occluded = TraceOccluded(reference, rays, ctx);
    return a;
}

std::string DescribeRay(const Ray& r) {
    return "Ray{Vec3(" + Hex(r.origin.x) + ", " + Hex(r.origin.y) + ", " + Hex(r.origin.z) +
           "), Vec3(" + Hex(r.dir.x) + ", " + Hex(r.dir.y) + ", " + Hex(r.dir.z) +
           "), Interval{" + Hex(r.t.min) + ", " + Hex(r.t.max) + "}}";
}

std::string CompareHits(const std::vector<Ray>& rays, const std::vector<Hit>& expected,
                        const std::vector<Hit>& actual, size_t maxReport) {
    if (expected.size() != actual.size()) {
        return "hit lists differ in length: " + std::to_string(expected.size()) + " vs " +
               std::to_string(actual.size());
    }
    size_t nBad = 0;
    std::string report;
    for (size_t i = 0; i < expected.size(); ++i) {
        const Hit& e = expected[i];
        const Hit& a = actual[i];
        // Bitwise on t (both +inf on a miss).
        if (e.primId == a.primId && std::memcmp(&e.t, &a.t, sizeof(float)) == 0) continue;
        if (nBad++ < maxReport) {
            report += "\n  ray " + std::to_string(i) + ": expected id " +
                      std::to_string(e.primId) + " t " + Hex(e.t) + ", got id " +
                      std::to_string(a.primId) + " t " + Hex(a.t) + "\n    " +
                      (i < rays.size() ? DescribeRay(rays[i]) : std::string("(no ray)"));
        }
    }
    if (nBad == 0) return "";
    return std::to_string(nBad) + " of " + std::to_string(expected.size()) +
           " hits differ:" + report;
}

std::vector<Ray> AxisParallelRaysOnPlanes(const Aabb& box,
                                          const std::array<std::vector<float>, 3>& planes,
                                          size_t stride) {
    std::vector<Ray> rays;
    for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        for (size_t i = 0; i < planes[b].size(); i += stride) {
            for (size_t j = 0; j < planes[c].size(); j += stride) {
                for (int s = 0; s < 8; ++s) {
                    Ray r;
                    r.origin[b] = planes[b][i];
                    r.origin[c] = planes[c][j];
                    const bool inside = s & 4;
                    r.origin[a] = inside ? 0.5f * (box.lo[a] + box.hi[a])
                                         : ((s & 1) ? box.lo[a] - 1.0f : box.hi[a] + 1.0f);
                    r.dir[a] = (s & 1) ? 1.0f : -1.0f;
                    r.dir[b] = (s & 2) ? -0.0f : 0.0f;
                    r.dir[c] = (s & 2) ? 0.0f : -0.0f;
                    rays.push_back(r);
                }
            }
        }
    }
    return rays;
}

Scene HandScene() {
    SceneDesc d;
    d.materials.push_back(Material{});
    d.spheres.push_back(SphereDesc{DVec3(-2, 0, 0), 1.0});
    d.spheres.push_back(SphereDesc{DVec3(2, 0, 0), 1.0});
    PolygonDesc tri;
    tri.vertices = {DVec3(-1, 0, -1), DVec3(1, 0, -1), DVec3(0, 0, 1)};
    d.polygons.push_back(tri);
    d.prims.push_back(PrimDesc{PrimKind::kSphere, 0, 0, 1});
    d.prims.push_back(PrimDesc{PrimKind::kSphere, 1, 0, 2});
    d.prims.push_back(PrimDesc{PrimKind::kTriangle, 0, 0, 3});
    return BuildScene(d, BuildOptions{});
}

}  // namespace setmpi::testutil
