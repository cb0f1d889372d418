// The single-process render that the tests of the distributed roles compare with: the
// Renderer over the accelerator the settings ask for, every grid row of the camera's frame.
#pragma once

#include "common/factory/accel_settings.h"
#include "common/geometry/scene.h"
#include "common/render/render.h"
#include "common/render/render_settings.h"

namespace setmpi {

struct SingleRender {
    FrameBuffers buffers;
    RenderStats stats;
};

// The frame of the scene's camera; `corners`: the SPD's grid of corner rays (--spd).
FrameSpec CameraFrame(const Scene& scene, bool corners);

SingleRender RenderSingle(const Scene& scene, const AccelSettings& accel,
                          const RenderSettings& render, bool corners);

// Expects the ray counts of interface.md's "rays" section of `got` to be those of `want`.
void ExpectSameRayCounts(const RenderStats& got, const RenderStats& want);

}  // namespace setmpi
