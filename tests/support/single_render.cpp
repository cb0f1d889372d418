#include "support/single_render.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/factory/accel_factory.h"

namespace setmpi {

FrameSpec CameraFrame(const Scene& scene, bool corners) {
    FrameSpec f;
    f.width = scene.camera.width;
    f.height = scene.camera.height;
    f.corners = corners;
    return f;
}

SingleRender RenderSingle(const Scene& scene, const AccelSettings& accel,
                          const RenderSettings& render, bool corners) {
    const FrameSpec frame = CameraFrame(scene, corners);
    StructureFacts facts;
    const auto accelerator = MakeAccelerator(scene, accel, facts);
    SingleRender s;
    s.buffers.Resize(frame.GridWidth(), frame.GridHeight(), render.aovCost);
    std::vector<int> rows;
    for (int j = 0; j < frame.GridHeight(); ++j) rows.push_back(j);
    Renderer(scene, *accelerator, render, frame).RenderRows(rows, s.buffers, s.stats, nullptr);
    return s;
}

void ExpectSameRayCounts(const RenderStats& got, const RenderStats& want) {
    EXPECT_EQ(got.eye.rays, want.eye.rays);
    EXPECT_EQ(got.shadow.rays, want.shadow.rays);
    EXPECT_EQ(got.secondary.rays, want.secondary.rays);
    EXPECT_EQ(got.primaryHit, want.primaryHit);
    EXPECT_EQ(got.shadowBlocked, want.shadowBlocked);
    EXPECT_EQ(got.secondaryHit, want.secondaryHit);
    EXPECT_EQ(got.reflected, want.reflected);
    EXPECT_EQ(got.refracted, want.refracted);
}

}  // namespace setmpi
