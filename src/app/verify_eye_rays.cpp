#include "app/verify_eye_rays.h"

#include <algorithm>
#include <string>
#include <vector>

#include "common/accel/classical.h"
#include "common/util/errors.h"
#include "common/util/parallel_for.h"

namespace setmpi {

EyeRayCheck VerifyEyeRays(const Scene& scene, const FrameSpec& frame, const RenderSettings& render,
                          const FrameBuffers& buffers, uint64_t every, int threads) {
    EyeRayCheck check;
    check.every = every;
    const Classical brute(scene);
    const Renderer renderer(scene, brute, render, frame);  // its eye rays only
    const uint64_t w = uint64_t(buffers.gridWidth);
    const uint64_t n = w * uint64_t(buffers.gridHeight);
    const uint64_t count = (n + every - 1) / every;
    std::vector<uint8_t> differs(count, 0);
    ParallelParts(count, std::max(1, threads), [&](size_t b, size_t e, int) {
        TraceContext ctx(scene.NumPrims());
        for (size_t q = b; q < e; ++q) {
            const uint64_t k = q * every;
            const Hit ref = brute.Intersect(renderer.GridRay(int(k % w), int(k / w)), ctx);
            const size_t at = buffers.At(k);
            differs[q] = ref.primId != buffers.ids[at] ||
                         (ref.primId >= 0 && ref.t != buffers.t[at]);
        }
    });
    check.rays = count;
    for (uint64_t q = 0; q < count; ++q) {
        if (!differs[q]) continue;
        if (check.differ++ == 0) {
            check.firstX = int((q * every) % w);
            check.firstY = int((q * every) / w);
        }
    }
    return check;
}

EyeRayCheck CheckedAgainstBruteForce(const Scene& scene, const FrameSpec& frame,
                                     const FrameBuffers& buffers, const Options& options) {
    const EyeRayCheck c = VerifyEyeRays(scene, frame, options.render, buffers,
                                        options.verifyEvery, options.render.threads);
    if (c.differ) {
        throw RuntimeFailure("--verify-every " + std::to_string(c.every) + ": " +
                             std::to_string(c.differ) + " of " + std::to_string(c.rays) +
                             " eye rays hit otherwise than brute force, the first at grid point (" +
                             std::to_string(c.firstX) + ", " + std::to_string(c.firstY) +
                             "): no output written");
    }
    return c;
}

}  // namespace setmpi
