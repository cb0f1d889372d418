// Random scenes and rays for the exactness tests of every accelerator (octree, SET, ...) against
// the brute-force tracer, plus small helpers to trace ray lists and compare hit lists.
//
// Scenes are built the way a loader would: a SceneDesc in world coordinates, double precision,
// then BuildScene. Everything is a pure function of the options (seeded std::mt19937_64, our own
// uniform mapping, so the same seed gives the same scene with any standard library).
//
// Typical use:
//   RandomSceneOptions so;  so.nPrims = 500;  so.seed = 7;  so.layout = Layout::kClustered;
//   so.kinds = KindWeights::Only(PrimKind::kCone);
//   const Scene scene = RandomScene(so);
//   const std::vector<Ray> rays = RandomRays(scene, 10000, RandomRayOptions{.seed = 7});
//   Classical ref(scene);  MyAccel acc(scene);
//   TraceContext c1(scene.NumPrims()), c2(scene.NumPrims());
//   EXPECT_EQ(CompareHits(rays, TraceNearest(ref, rays, c1), TraceNearest(acc, rays, c2)), "");
#pragma once

#include <cmath>

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "common/accel/accel.h"
#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"
#include "common/geometry/scene_desc.h"

namespace setmpi::testutil {

// Relative weights of the kinds of primitive drawn; zero leaves a kind out.
struct KindWeights {
    double spheres = 1.0;
    double triangles = 1.0;        // 3-vertex polygons (PrimKind::kTriangle)
    double convexPolygons = 1.0;   // 4..9 vertices, convex
    double concavePolygons = 1.0;  // 4..12 vertices, star-shaped and concave
    double cones = 1.0;            // cones, truncated cones and cylinders

    static KindWeights Only(PrimKind kind);  // kPolygon: convex and concave alike
};

enum class Layout {
    kSpread,     // centres uniform in the cube
    kClustered,  // centres gaussian around a few cluster centres (deep trees, many overlaps)
};

struct RandomSceneOptions {
    size_t nPrims = 100;
    uint64_t seed = 1;
    KindWeights kinds;
    Layout layout = Layout::kSpread;
    int nClusters = 4;
    double clusterSigma = 0.04;  // of a cluster, as a fraction of `extent`

    DVec3 center{0.0};  // world position of the scene; e.g. 1e6 exercises the local rebasing
    double extent = 10.0;  // centres lie in center +- extent
    // Primitive size (sphere radius, polygon circumradius, cone height), as a fraction of
    // `extent`, drawn log-uniformly in [minSize, maxSize].
    double minSize = 0.004;
    double maxSize = 0.08;

    // Triangles, polygons and cone axes lying in (or along) coordinate planes, with their
    // coordinates snapped to a grid of extent/16: many primitive-box faces then coincide.
    double axisAlignedFraction = 0.15;
    // Triangles emitted as a pair sharing an edge (a quad split in two): watertightness.
    double quadPairFraction = 0.1;
    // Exact repeats of an earlier primitive, with a later id: equal t, the lower id must win.
    double duplicateFraction = 0.02;
    // Zero-radius spheres, collinear polygons, zero-height cones (flag kDegenerate).
    double degenerateFraction = 0.0;
    // Negative radii (spheres and cones): only the inside is a hit.
    double insideVisibleFraction = 0.05;
    // Material with transmittance > 0 (two-sided).
    double transmitterFraction = 0.05;
};

// A scene description (with a camera looking at the scene from +z, 3 extents away).
SceneDesc RandomSceneDesc(const RandomSceneOptions& options);
Scene RandomScene(const RandomSceneOptions& options, const BuildOptions& build = {});

struct RandomRayOptions {
    uint64_t seed = 1;
    // Origins: uniform in scene.bounds, or with one coordinate set to a plane value (a face of a
    // random primitive's box, or one of `planes`), or else outside the box (on a sphere of
    // 1.5 box diagonals around its centre).
    double insideFraction = 0.35;
    double onPlaneFraction = 0.25;
    double outsideDiagonals = 1.5;  // the radius of that sphere, in box diagonals
    // Directions: toward a random point of a random primitive's box (likely hits), else
    // uniform on the sphere. Then, independently, some become axis-parallel (+-e_a, the other
    // components +0 or -0) or get one or two components zeroed (+0 or -0); the origin is then
    // moved so the ray still passes through the aimed point when it can.
    double aimedFraction = 0.7;
    double axisParallelFraction = 0.08;
    double zeroComponentFraction = 0.08;
    double negativeZeroShare = 0.5;  // share of the zeroed components that are -0.0f
    // Finite intervals [tmin, tmax] (shadow-ray like); the others are [0, inf).
    double segmentFraction = 0.1;
    // Extra plane values per axis for on-plane origins (an accelerator's split planes); with a
    // zeroed direction component on that axis the ray runs inside the plane.
    std::array<std::vector<float>, 3> planes;
};

std::vector<Ray> RandomRays(const Scene& scene, size_t n, const RandomRayOptions& options);

// One ray per pixel centre of a width x height image from the scene's camera (interface.md),
// row-major from the top-left.
std::vector<Ray> PrimaryRays(const Scene& scene, int width, int height);

std::vector<Hit> TraceNearest(const Accelerator& accel, const std::vector<Ray>& rays,
                              TraceContext& ctx);
std::vector<char> TraceOccluded(const Accelerator& accel, const std::vector<Ray>& rays,
                                TraceContext& ctx);

// Brute force's answers for `rays` (the classical tracer): what every exactness test expects.
struct BruteAnswers {
    std::vector<Hit> nearest;
    std::vector<char> occluded;
};
BruteAnswers BruteForceAnswers(const Scene& scene, const std::vector<Ray>& rays);

// "" when both lists hold the same id and bit-identical t for every ray; otherwise the number of
// mismatches and the first `maxReport` of them, each with its ray in hex floats (reproducible).
std::string CompareHits(const std::vector<Ray>& rays, const std::vector<Hit>& expected,
                        const std::vector<Hit>& actual, size_t maxReport = 3);

// A ray as C++ source in hex floats, e.g. for pasting a failing case into a test.
std::string DescribeRay(const Ray& ray);

// Axis-parallel rays (every zero sign) from points on pairs of the given planes (every
// `stride`-th), starting inside `box` and from both sides outside it: rays that run inside
// the planes an accelerator splits or slices at.
std::vector<Ray> AxisParallelRaysOnPlanes(const Aabb& box,
                                          const std::array<std::vector<float>, 3>& planes,
                                          size_t stride);

// The scene the hand-counted statistics tests work out on paper: A, a unit sphere at
// (-2, 0, 0) (id 0); B, a unit sphere at (2, 0, 0) (id 1); C, the triangle (-1, 0, -1),
// (1, 0, -1), (0, 0, 1) in the plane y = 0 (id 2).
Scene HandScene();

// Two unit vectors completing unit n to a right-handed frame (u x v = n).
void Basis(const DVec3& n, DVec3& u, DVec3& v);

// The uniform generator behind the helpers, exposed for tests that want more of the same.
class Rng {
public:
    explicit Rng(uint64_t seed) : engine_(seed) {}
    double Uniform() { return double(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
    double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
    bool Chance(double p) { return Uniform() < p; }
    double LogUniform(double lo, double hi) { return std::exp(Uniform(std::log(lo), std::log(hi))); }
    int Int(int lo, int hi) { return lo + int(engine_() % uint64_t(hi - lo + 1)); }  // [lo, hi]
    uint64_t Below(uint64_t n) { return n ? engine_() % n : 0; }
    double Gaussian();
    DVec3 UnitVector();
    DVec3 InBall();  // uniform in the unit ball

private:
    std::mt19937_64 engine_;
};

}  // namespace setmpi::testutil
