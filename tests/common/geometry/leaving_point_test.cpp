// Self-intersection ("acne"): a shadow or reflection ray leaving a hit point from
// LeavingPoint never hits the surface it leaves, on every vendored SPD scene. The same rays
// started at the hit point itself do hit it, so the test can see acne when there is some.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "common/accel/classical.h"
#include "common/geometry/leaving_point.h"
#include "common/geometry/primitives.h"
#include "support/random_scenes.h"
#include "common/scene/loaders.h"

namespace setmpi {
namespace {

struct AcneCount {
    size_t rays = 0, acne = 0, acneWithoutOffset = 0;
};

// A hit on the primitive the ray leaves, closer than a thousandth of the primitive's size.
bool Acne(const Scene& scene, uint32_t id, const Ray& r) {
    float t;
    if (!IntersectPrimitive(scene, id, r, t)) return false;
    const Vec3 e = scene.primBounds[id].Extent();
    return t < 1e-3f * std::max(std::max(e.x, e.y), e.z);
}

AcneCount CountAcne(const Scene& scene, int w, int h) {
    AcneCount c;
    const Classical brute(scene);
    TraceContext ctx(scene.NumPrims());
    for (const Ray& eye : testutil::PrimaryRays(scene, w, h)) {
        const Hit hit = brute.Intersect(eye, ctx);
        if (!hit.Valid()) continue;
        const uint32_t id = uint32_t(hit.primId);
        const Vec3 p = eye.origin + hit.t * eye.dir;
        const Vec3 ng = GeometricNormal(scene, id, p);
        const bool front = glm::dot(ng, eye.dir) < 0.0f;
        auto check = [&](const Vec3& dir, float tMax) {
            const Vec3 side = glm::dot(ng, dir) > 0.0f ? ng : -ng;
            ++c.rays;
            c.acne += Acne(scene, id, Ray{LeavingPoint(scene, p, side, hit.primId), dir,
                                          Interval{0.0f, tMax}});
            c.acneWithoutOffset += Acne(scene, id, Ray{p, dir, Interval{0.0f, tMax}});
        };
        for (const Light& l : scene.lights) {
            const Vec3 to = l.position - p;
            const float dist = glm::length(to);
            const Vec3 dir = to / dist;
            if (glm::dot(front ? ng : -ng, dir) > 0.0f) check(dir, dist);
        }
        const Vec3 n = front ? ng : -ng;
        check(glm::normalize(eye.dir - 2.0f * glm::dot(eye.dir, n) * n), kInf);
    }
    return c;
}

TEST(Acne, NoShadowOrReflectionRayHitsTheSurfaceItLeaves) {
    size_t withoutOffset = 0;
    for (const char* name : {"balls_2", "gears_2", "mount_2", "rings_2", "teapot_2", "tetra_2",
                             "tree_2", "balls_1", "gears_1", "teapot_1"}) {
        const std::string path = std::string(SET_SOURCE_DIR) + "/tests/data/" + name + ".nff";
        const Scene scene = BuildScene(LoadNff(path), BuildOptions{TwoSided::kPatches});
        const AcneCount c = CountAcne(scene, 48, 48);
        EXPECT_GT(c.rays, 500u) << name;
        EXPECT_EQ(c.acne, 0u) << name << ": of " << c.rays << " rays";
        withoutOffset += c.acneWithoutOffset;
    }
    // Started on the surface itself, some of the same rays do hit it: the test sees acne.
    EXPECT_GT(withoutOffset, 0u);
}

// The default SPD scenes from ../shared, where present.
TEST(Acne, NoneOnTheDefaultSpdScenes) {
    const std::string dir = std::string(SET_SOURCE_DIR) + "/../shared/scenes/spd/";
    size_t found = 0;
    for (const char* name : {"balls", "gears", "lattice", "mount", "rings", "teapot", "tetra",
                             "tree"}) {
        const std::string path = dir + name + ".nff";
        if (!std::ifstream(path)) continue;
        ++found;
        const Scene scene = BuildScene(LoadNff(path), BuildOptions{TwoSided::kPatches});
        const AcneCount c = CountAcne(scene, 32, 32);
        EXPECT_EQ(c.acne, 0u) << name << ": of " << c.rays << " rays";
    }
    if (found == 0) GTEST_SKIP() << "../shared/scenes/spd not found next to the project";
}

}  // namespace
}  // namespace setmpi
