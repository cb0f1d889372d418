// SET's packets (set/packets/walk.h): bundles of 16 coherent rays, as a 4 x 4 tile of eye rays
// is, from origins outside the box, inside it, inside extents and on slice planes, must get
// brute force's nearest hit for every ray, and its any-hit answer as shadow rays; and the
// packets must really be walked (their shared box steps show in the counters), or these
// tests would only test the single walk.
// ExpectTracerMatches (set_tracer_test.cpp) also gives every exactness test's rays to
// IntersectMany, 16 at a time, which makes incoherent packets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/accel/classical.h"
#include "common/set/packets/start.h"
#include "support/random_scenes.h"
#include "common/set/tracer.h"

namespace setmpi {
namespace {

using testutil::Rng;

constexpr int kSide = 4;  // bundles of kSide x kSide rays

Vec3 ToVec(const DVec3& v) { return Vec3(float(v.x), float(v.y), float(v.z)); }

DVec3 PointIn(const Aabb& b, Rng& rng) {
    return DVec3(rng.Uniform(b.lo.x, b.hi.x), rng.Uniform(b.lo.y, b.hi.y),
                 rng.Uniform(b.lo.z, b.hi.z));
}

// A random primitive's box (a non-degenerate one, if there is any).
const Aabb& SomeBox(const Scene& scene, Rng& rng) {
    for (int tries = 0; tries < 16; ++tries) {
        const Aabb& b = scene.primBounds[rng.Below(scene.primBounds.size())];
        if (b.lo.x <= b.hi.x) return b;
    }
    return scene.bounds;
}

struct Bundle {
    std::vector<Ray> rays;
    bool coherent = false;  // spread of at most 1e-2 radians
};

// kSide x kSide rays from one origin around one direction. Some bundles have a component
// zeroed in every ray (+0 or -0: the rays run parallel to a slice plane), some straddle a
// coordinate plane (a component of both signs within the bundle).
Bundle MakeBundle(const Scene& scene, Rng& rng) {
    const Aabb& box = scene.bounds;
    const DVec3 lo(box.lo), hi(box.hi);
    const DVec3 centre = 0.5 * (lo + hi);
    const double diag = std::max(glm::length(hi - lo), 1e-3);
    DVec3 origin;
    const double kind = rng.Uniform();
    if (kind < 0.4) {
        origin = centre + 1.5 * diag * rng.UnitVector();  // outside, as an eye
    } else if (kind < 0.6) {
        origin = PointIn(box, rng);  // inside the box
    } else if (kind < 0.8) {
        const Aabb& b = SomeBox(scene, rng);  // inside an extent
        origin = 0.5 * (DVec3(b.lo) + DVec3(b.hi));
    } else {
        const Aabb& b = SomeBox(scene, rng);  // on an extent's face: on a slice plane
        origin = PointIn(b, rng);
        const int a = rng.Int(0, 2);
        origin[a] = rng.Chance(0.5) ? b.lo[a] : b.hi[a];
    }
    DVec3 c = rng.Chance(0.8) ? PointIn(SomeBox(scene, rng), rng) - origin : rng.UnitVector();
    if (glm::length(c) < 1e-9) c = rng.UnitVector();
    c = glm::normalize(c);
    const double shape = rng.Uniform();
    int zeroAxis = -1;
    if (shape < 0.15) {
        zeroAxis = rng.Int(0, 2);  // every ray parallel to that axis's slices
        c[zeroAxis] = 0.0;
        if (glm::length(c) < 1e-9) c[(zeroAxis + 1) % 3] = 1.0;
        c = glm::normalize(c);
    } else if (shape < 0.3) {
        c[rng.Int(0, 2)] = 0.0;  // the bundle straddles that coordinate plane
        if (glm::length(c) < 1e-9) c = DVec3(0, 0, 1);
        c = glm::normalize(c);
    }
    DVec3 u, v;
    testutil::Basis(c, u, v);
    const double spread = rng.LogUniform(1e-5, 0.3);
    const bool negZero = rng.Chance(0.5);
    Interval interval{0.0f, kInf};
    const double range = rng.Uniform();
    if (range < 0.15) interval.min = float(rng.Uniform(0.0, 2.0 * diag));
    if (range > 0.85) interval.max = float(rng.Uniform(0.0, 3.0 * diag));
    Bundle bundle;
    bundle.coherent = spread <= 1e-2;
    for (int j = 0; j < kSide; ++j) {
        for (int i = 0; i < kSide; ++i) {
            DVec3 d = c + spread * ((i - 1.5) * u + (j - 1.5) * v);
            if (zeroAxis >= 0) d[zeroAxis] = 0.0;
            Vec3 df = ToVec(glm::normalize(d));
            if (zeroAxis >= 0) df[zeroAxis] = negZero ? -0.0f : 0.0f;
            bundle.rays.push_back(Ray{ToVec(origin), df, interval});
        }
    }
    return bundle;
}

// Traces `nBundles` bundles through SET one ray at a time and in packets, and expects brute
// force's hits from both. Adds the box steps of the coherent bundles to the two totals.
void ExpectBundlesExact(const Scene& scene, const SetTracer& set, size_t nBundles,
                        uint64_t seed, const std::string& what, uint64_t& singleSteps,
                        uint64_t& packetSteps) {
    SCOPED_TRACE(what);
    Rng rng(seed);
    const Classical reference(scene);
    TraceContext refCtx(scene.NumPrims()), oneCtx(scene.NumPrims()), manyCtx(scene.NumPrims()),
        occCtx(scene.NumPrims());
    size_t nOccBad = 0;
    std::vector<Ray> all;
    std::vector<Hit> expected, packed;
    for (size_t k = 0; k < nBundles; ++k) {
        const Bundle b = MakeBundle(scene, rng);
        Hit hits[kSide * kSide];
        const uint64_t manyBefore = manyCtx.counters.steps;
        set.IntersectMany(b.rays.data(), b.rays.size(), manyCtx, hits);
        // The same bundle as shadow rays: any hit, and at most one hit test a ray.
        bool occluded[kSide * kSide];
        const uint64_t hitsBefore = occCtx.counters.testHits;
        set.OccludedCoherent(b.rays.data(), b.rays.size(), occCtx, occluded);
        EXPECT_LE(occCtx.counters.testHits - hitsBefore, b.rays.size());
        uint64_t oneSteps = 0;
        for (size_t i = 0; i < b.rays.size(); ++i) {
            all.push_back(b.rays[i]);
            expected.push_back(reference.Intersect(b.rays[i], refCtx));
            packed.push_back(hits[i]);
            if (occluded[i] != expected.back().Valid() && nOccBad++ < 3) {
                ADD_FAILURE() << "OccludedCoherent " << occluded[i] << " for "
                              << testutil::DescribeRay(b.rays[i]);
            }
            const uint64_t before = oneCtx.counters.steps;
            set.Intersect(b.rays[i], oneCtx);
            oneSteps += oneCtx.counters.steps - before;
        }
        if (b.coherent) {
            singleSteps += oneSteps;
            packetSteps += manyCtx.counters.steps - manyBefore;
        }
    }
    EXPECT_EQ(testutil::CompareHits(all, expected, packed), "");
    EXPECT_EQ(manyCtx.counters.rays, all.size());
    EXPECT_EQ(occCtx.counters.rays, all.size());
}

TEST(SetPackets, CoherentBundlesEqualBruteForce) {
    const struct {
        size_t nPrims, nBundles;
    } sizes[] = {{1, 1500}, {20, 1500}, {500, 600}, {3000, 80}};
    uint64_t seed = 9100, singleSteps = 0, packetSteps = 0;
    for (testutil::Layout layout : {testutil::Layout::kSpread, testutil::Layout::kClustered}) {
        for (const auto& size : sizes) {
            testutil::RandomSceneOptions so;
            so.nPrims = size.nPrims;
            so.seed = ++seed;
            so.layout = layout;
            so.degenerateFraction = 0.05;
            if (layout == testutil::Layout::kClustered) so.maxSize = 0.03;
            if (size.nPrims == 1) so.maxSize = 0.5;
            const Scene scene = testutil::RandomScene(so);
            SetOptions packets;
            packets.packets = true;  // the default only where the build has AVX
            const SetTracer set(scene, packets);
            ASSERT_TRUE(set.TracesPackets());
            ExpectBundlesExact(scene, set, size.nBundles, seed,
                               std::string(layout == testutil::Layout::kSpread ? "spread"
                                                                               : "clustered") +
                                   " n=" + std::to_string(size.nPrims) +
                                   " seed=" + std::to_string(seed),
                               singleSteps, packetSteps);
            if (::testing::Test::HasFailure()) return;
        }
    }
    // A packet reads a box once for all its rays: far fewer steps than its rays alone take.
    EXPECT_LT(2 * packetSteps, singleSteps);
}

// The any-hit queries, the markings and the slice walk trace one ray at a time: IntersectMany
// still gives every ray its hit, and says it walks no packets.
TEST(SetPackets, OtherOptionsTraceRaysAlone) {
    testutil::RandomSceneOptions so;
    so.nPrims = 300;
    so.seed = 9200;
    const Scene scene = testutil::RandomScene(so);
    SetOptions marked;
    marked.marking = kMarkSphere;
    SetOptions slices;
    slices.walk = SetWalk::kSlices;
    SetOptions off;
    off.packets = false;
    for (const SetOptions& o : {marked, slices, off}) {
        const SetTracer set(scene, o);
        EXPECT_FALSE(set.TracesPackets());
        uint64_t a = 0, b = 0;
        ExpectBundlesExact(scene, set, 200, 9201, "options", a, b);
        EXPECT_EQ(a, b);  // the same walk, ray by ray
    }
}

// The packet's start is BeginSetRay's, lane by lane, bit for bit: on random rays (inside and
// outside the box, on its faces, axis-parallel, with +-0 components, finite intervals) and
// partial packets.
TEST(SetPackets, StartEqualsBeginSetRayLaneByLane) {
    testutil::RandomSceneOptions so;
    so.nPrims = 200;
    so.seed = 9300;
    const Scene scene = testutil::RandomScene(so);
    const SetTracer set(scene, SetOptions{});
    const Aabb& box = set.Structure().Box();
    const float scale = set.Structure().Scale();
    testutil::RandomRayOptions ro;
    ro.seed = 9301;
    ro.axisParallelFraction = 0.2;
    ro.zeroComponentFraction = 0.2;
    ro.segmentFraction = 0.3;
    ro.planes = {std::vector<float>{box.lo.x, box.hi.x}, std::vector<float>{box.lo.y, box.hi.y},
                 std::vector<float>{box.lo.z, box.hi.z}};
    std::vector<Ray> rays = testutil::RandomRays(scene, 20000, ro);
    // And rays from just outside the box's faces, where the start's tolerance decides
    // (0.5 to 3 of it off the face), into the box or along the face (+-0 across it).
    const Vec3 centre = 0.5f * (box.lo + box.hi);
    for (int a = 0; a < 3; ++a) {
        for (int side = 0; side < 2; ++side) {
            for (float k : {0.0f, 0.5f, 1.5f, 2.5f, 3.0f}) {
                for (int dirKind = 0; dirKind < 3; ++dirKind) {
                    Ray r;
                    r.origin = centre;
                    const float face = side ? box.hi[a] : box.lo[a];
                    r.origin[a] = face;
                    const float tol = RayFrame(r, scale).Tolerance(0.0f);
                    r.origin[a] = face + (side ? 1.0f : -1.0f) * k * tol;
                    r.dir = glm::normalize(Vec3(0.3f, -0.5f, 0.7f));
                    if (dirKind == 0) r.dir[a] = side ? -1.0f : 1.0f;  // into the box
                    else r.dir[a] = dirKind == 1 ? 0.0f : -0.0f;       // along the face
                    rays.push_back(r);
                }
            }
        }
    }
    size_t inBox = 0, outside = 0, nBad = 0;
    for (size_t i = 0; i < rays.size(); i += kPacketRays) {
        const size_t n = std::min(rays.size() - i, size_t(1 + i / kPacketRays % kPacketRays));
        RayPacket p;
        const PacketStart start = BeginPacketRays(rays.data() + i, n, box, scale, p);
        EXPECT_EQ(start.inBox >> n, 0u);  // nothing past the packet's rays
        for (size_t l = 0; l < n; ++l) {
            SetRayFrame f;
            const bool in = BeginSetRay(rays[i + l], box, scale, f);
            const bool packetIn = (start.inBox >> l) & 1u;
            bool same = in == packetIn;
            if (in && packetIn) {
                ++inBox;
                outside += f.startsOutside;
                same = f.tStart == start.tStart[l] && f.tEnd == start.tEnd[l] &&
                       f.startsOutside == bool((start.startsOutside >> l) & 1u) &&
                       f.inv == Vec3(p.inv[0][l], p.inv[1][l], p.inv[2][l]) && f.oMag == p.oMag[l];
            }
            if (!same && nBad++ < 3) {
                ADD_FAILURE() << "lane " << l << " starts unlike BeginSetRay: "
                              << testutil::DescribeRay(rays[i + l]);
            }
        }
    }
    // Both kinds of start were met.
    EXPECT_GT(inBox, 1000u);
    EXPECT_GT(outside, 100u);
    EXPECT_GT(inBox - outside, 100u);
}

}  // namespace
}  // namespace setmpi
