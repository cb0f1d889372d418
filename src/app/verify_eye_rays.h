// --verify-every N: after a render, every Nth eye ray of the ray grid traced again by brute
// force and compared with the hit map the render left (the id and the t, bit for bit), so a
// user can check a structure's exactness on scenes too large for a whole brute-force image.
#pragma once

#include <cstdint>

#include "app/options.h"
#include "common/geometry/scene.h"
#include "common/render/render.h"
#include "common/report/run_report.h"

namespace setmpi {

// Grid points k = 0, every, 2 every, ... (row by row), their eye rays as the render makes
// them; brute force on `threads` threads.
EyeRayCheck VerifyEyeRays(const Scene& scene, const FrameSpec& frame, const RenderSettings& render,
                          const FrameBuffers& buffers, uint64_t every, int threads);

// The check of --verify-every (options.verifyEvery > 0): throws RuntimeFailure naming how
// many rays differ and the first one's grid point, so the run leaves no outputs.
EyeRayCheck CheckedAgainstBruteForce(const Scene& scene, const FrameSpec& frame,
                                     const FrameBuffers& buffers, const Options& options);

}  // namespace setmpi
