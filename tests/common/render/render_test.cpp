// Tests of src/common/render/render.cpp: the eye-ray grid under both --fov conventions.
#include "common/render/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include "common/geometry/scene.h"

namespace setmpi {
namespace {

// GridRay needs no accelerator: one that never hits.
class NoHits final : public Accelerator {
public:
    std::string Name() const override { return "none"; }
    Hit Intersect(const Ray&, TraceContext&) const override { return Hit{}; }
    bool Occluded(const Ray&, TraceContext&) const override { return false; }
    size_t Bytes() const override { return 0; }
};

constexpr double kAngleDeg = 40.0;

Scene CameraScene() {
    SceneDesc d;
    d.camera.from = DVec3(0.0, 0.0, 5.0);
    d.camera.at = DVec3(0.0);
    d.camera.up = DVec3(0.0, 1.0, 0.0);
    d.camera.angleDeg = kAngleDeg;
    return BuildScene(d, BuildOptions{});
}

double AngleDeg(const Vec3& a, const Vec3& b) {
    const double c = glm::dot(glm::normalize(DVec3(a)), glm::normalize(DVec3(b)));
    return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

// The angle between the top and bottom grid ray of the middle column of a w x h frame (odd w
// for pixel centres, so that column lies on the axis).
double OuterAngle(bool corners, FovConvention fov, int w, int h) {
    const Scene scene = CameraScene();
    NoHits accel;
    RenderSettings o;
    FrameSpec frame;
    frame.width = w;
    frame.height = h;
    frame.corners = corners;
    frame.fov = fov;
    const Renderer r(scene, accel, o, frame);
    const int mid = frame.GridWidth() / 2;
    return AngleDeg(r.GridRay(mid, 0).dir, r.GridRay(mid, frame.GridHeight() - 1).dir);
}

// The view angle of a frustum whose half-angle's tangent is `factor` times the camera's.
double ScaledAngleDeg(double factor) {
    return 2.0 * std::atan(factor * std::tan(kAngleDeg * M_PI / 360.0)) * 180.0 / M_PI;
}

TEST(GridRay, EdgesCornerGridSpansTheViewAngle) {
    EXPECT_NEAR(OuterAngle(true, FovConvention::kEdges, 8, 8), kAngleDeg, 1e-4);
}

TEST(GridRay, EdgesPixelCentresLieHalfAPixelInside) {
    // Centres of rows 0 and 7 of 8: tan = +-(7/8) tan(angle/2).
    EXPECT_NEAR(OuterAngle(false, FovConvention::kEdges, 9, 8), ScaledAngleDeg(7.0 / 8.0), 1e-4);
}

TEST(GridRay, CentersPixelCentresSpanTheViewAngle) {
    EXPECT_NEAR(OuterAngle(false, FovConvention::kCenters, 9, 8), kAngleDeg, 1e-4);
    EXPECT_NEAR(OuterAngle(false, FovConvention::kCenters, 7, 9), kAngleDeg, 1e-4);
}

TEST(GridRay, CentersCornerGridReachesHalfAPixelBeyond) {
    // The image pixels' centres at +-angle/2, so corner rows 0 and 8 of an 8-row image at
    // tan = +-(8/7) tan(angle/2), and the corner rays wider than the view angle.
    EXPECT_NEAR(OuterAngle(true, FovConvention::kCenters, 8, 8), ScaledAngleDeg(8.0 / 7.0), 1e-4);
}

TEST(GridRay, CentersOfASingleRowFallBackToEdges) {
    const Scene scene = CameraScene();
    NoHits accel;
    RenderSettings o;
    FrameSpec edges{4, 1, false, FovConvention::kEdges};
    FrameSpec centers{4, 1, false, FovConvention::kCenters};
    const Ray a = Renderer(scene, accel, o, edges).GridRay(1, 0);
    const Ray b = Renderer(scene, accel, o, centers).GridRay(1, 0);
    EXPECT_EQ(a.dir, b.dir);
}

// NoHits, walked by tiles (the packet path of RenderRows).
class NoHitsByTiles final : public Accelerator {
public:
    std::string Name() const override { return "none-tiles"; }
    Hit Intersect(const Ray&, TraceContext&) const override { return Hit{}; }
    bool Occluded(const Ray&, TraceContext&) const override { return false; }
    bool TracesPackets() const override { return true; }
    size_t Bytes() const override { return 0; }
};

// The poll a distributed PU answers its messages in: called while the rows are traced, and
// only on the thread that called RenderRows (MPI is initialised for that thread alone).
void ExpectPolledOnCallerOnly(const Accelerator& accel, int threads) {
    const Scene scene = CameraScene();
    RenderSettings o;
    o.threads = threads;
    FrameSpec frame;
    frame.width = 1024;
    frame.height = 16;
    Renderer r(scene, accel, o, frame);
    std::mutex mutex;
    std::vector<std::thread::id> callers;
    r.SetPoll([&] {
        std::lock_guard<std::mutex> lock(mutex);
        callers.push_back(std::this_thread::get_id());
    });
    FrameBuffers buffers;
    buffers.Resize(frame.GridWidth(), frame.GridHeight(), false);
    std::vector<int> rows;
    for (int j = 0; j < frame.GridHeight(); ++j) rows.push_back(j);
    RenderStats stats;
    ASSERT_TRUE(r.RenderRows(rows, buffers, stats, nullptr));
    ASSERT_FALSE(callers.empty());
    for (const auto& id : callers) EXPECT_EQ(id, std::this_thread::get_id());
    if (threads == 1) {
        // Several polls a band of 4 rows of 1024 points: forwarding never waits for a band.
        EXPECT_GE(callers.size(), size_t(2 * frame.GridHeight()));
    }
}

TEST(RendererPoll, CalledWhileTracingRowsOnTheCallingThreadOnly) {
    NoHits rowsAlone;
    ExpectPolledOnCallerOnly(rowsAlone, 1);
    ExpectPolledOnCallerOnly(rowsAlone, 2);
}

TEST(RendererPoll, CalledWhileTracingTilesOnTheCallingThreadOnly) {
    NoHitsByTiles tiles;
    ExpectPolledOnCallerOnly(tiles, 1);
    ExpectPolledOnCallerOnly(tiles, 2);
}

}  // namespace
}  // namespace setmpi
