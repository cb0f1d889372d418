// Tests of --verify-every (src/app/verify_eye_rays.cpp): a render's own hits pass, one hit
// changed in the hit map is found at its grid point (and only when the stride reaches it),
// and the run's check throws naming it.
#include "app/verify_eye_rays.h"

#include <gtest/gtest.h>

#include "common/accel/classical.h"
#include "common/set/tracer.h"
#include "common/util/errors.h"
#include "support/random_scenes.h"

namespace setmpi {
namespace {

struct Rendered {
    Scene scene;
    FrameSpec frame;
    RenderSettings render;
    FrameBuffers buffers;
};

Rendered RenderWithSet() {
    testutil::RandomSceneOptions so;
    so.nPrims = 200;
    so.seed = 17;
    Rendered r{testutil::RandomScene(so), FrameSpec{}, RenderSettings{}, FrameBuffers{}};
    r.frame.width = 24;
    r.frame.height = 16;
    r.render.mode = Mode::kPrimary;
    r.buffers.Resize(r.frame.GridWidth(), r.frame.GridHeight(), false);
    const SetTracer set(r.scene, SetOptions{});
    Renderer renderer(r.scene, set, r.render, r.frame);
    std::vector<int> rows;
    for (int j = 0; j < r.frame.GridHeight(); ++j) rows.push_back(j);
    RenderStats stats;
    EXPECT_TRUE(renderer.RenderRows(rows, r.buffers, stats, nullptr));
    return r;
}

TEST(VerifyEyeRays, TheRendersOwnHitsPass) {
    const Rendered r = RenderWithSet();
    for (uint64_t every : {1, 5, 1000}) {
        const EyeRayCheck c = VerifyEyeRays(r.scene, r.frame, r.render, r.buffers, every, 2);
        EXPECT_EQ(c.rays, (uint64_t(24 * 16) + every - 1) / every);
        EXPECT_EQ(c.differ, 0u) << every;
    }
}

TEST(VerifyEyeRays, AChangedHitIsFoundAtItsPoint) {
    Rendered r = RenderWithSet();
    const size_t k = 5 * 24 + 10;  // grid point (10, 5): 130 = 26 * 5
    r.buffers.ids[k] = r.buffers.ids[k] < 0 ? 0 : -1;
    const EyeRayCheck every5 = VerifyEyeRays(r.scene, r.frame, r.render, r.buffers, 5, 1);
    EXPECT_EQ(every5.differ, 1u);
    EXPECT_EQ(every5.firstX, 10);
    EXPECT_EQ(every5.firstY, 5);
    EXPECT_EQ(VerifyEyeRays(r.scene, r.frame, r.render, r.buffers, 7, 1).differ, 0u);  // not on it
    Options options;
    options.render = r.render;
    options.verifyEvery = 5;
    try {
        CheckedAgainstBruteForce(r.scene, r.frame, r.buffers, options);
        FAIL() << "no throw";
    } catch (const RuntimeFailure& e) {
        EXPECT_NE(std::string(e.what()).find("1 of 77 eye rays"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("(10, 5)"), std::string::npos) << e.what();
    }
}

TEST(VerifyEyeRays, ADifferentTIsADifference) {
    Rendered r = RenderWithSet();
    size_t k = 0;
    while (k < r.buffers.ids.size() && r.buffers.ids[k] < 0) ++k;
    ASSERT_LT(k, r.buffers.ids.size());
    r.buffers.t[k] = std::nextafter(r.buffers.t[k], kInf);
    EXPECT_EQ(VerifyEyeRays(r.scene, r.frame, r.render, r.buffers, 1, 1).differ, 1u);
}

}  // namespace
}  // namespace setmpi
