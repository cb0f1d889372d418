#include "common/scene/setup.h"

#include <chrono>
#include <cmath>

#include "common/util/errors.h"
#include "common/scene/loaders.h"
#include "common/scene/transform.h"

namespace setmpi {
namespace {

double Since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A camera for a file without one (OBJ): looking at the centre of the bounding box from the
// +z side, slightly above, far enough for the whole box to fit in the view angle.
void DefaultCamera(SceneDesc& desc) {
    DVec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (const PolygonDesc& p : desc.polygons) {
        for (const DVec3& v : p.vertices) {
            lo = glm::min(lo, v);
            hi = glm::max(hi, v);
        }
    }
    for (const SphereDesc& s : desc.spheres) {
        lo = glm::min(lo, s.center - DVec3(std::abs(s.radius)));
        hi = glm::max(hi, s.center + DVec3(std::abs(s.radius)));
    }
    if (lo.x > hi.x) {
        lo = DVec3(-1.0);
        hi = DVec3(1.0);
    }
    const DVec3 centre = 0.5 * (lo + hi);
    const double radius = std::max(0.5 * glm::length(hi - lo), 1e-30);
    CameraDesc& c = desc.camera;
    c.angleDeg = 40.0;
    const double dist = radius / std::sin(c.angleDeg * M_PI / 360.0) * 1.05;
    c.at = centre;
    c.from = centre + dist * glm::normalize(DVec3(0.35, 0.3, 1.0));
    c.up = DVec3(0.0, 1.0, 0.0);
    c.hither = 0.0;
    if (c.width <= 0 || c.height <= 0) c.width = c.height = 512;
}

}  // namespace

void ApplyViewOptions(const SceneSettings& options, SceneDesc& desc) {
    if (!desc.hasView) DefaultCamera(desc);
    CameraDesc& c = desc.camera;
    if (options.from) c.from = *options.from;
    if (options.at) c.at = *options.at;
    if (options.up) c.up = *options.up;
    if (options.angle) c.angleDeg = *options.angle;
    if (options.spd) c.width = c.height = 512;
    if (options.width) c.width = *options.width;
    if (options.height) c.height = *options.height;

    const DVec3 dir = c.at - c.from;
    if (!(glm::length(dir) > 0.0)) {
        throw UsageError("the camera's from and at coincide: give --from or --at");
    }
    const DVec3 right = glm::cross(glm::normalize(dir), c.up);
    if (!(glm::length(right) > 1e-12 * glm::length(c.up))) {
        throw UsageError("the camera's up vector is parallel to the view direction: give --up");
    }

    if (!options.lights.empty()) {
        desc.lights.clear();
        for (const LightOverride& l : options.lights) {
            desc.lights.push_back(LightDesc{l.position, l.color, l.hasColor});
        }
    } else if (!desc.hasView && desc.lights.empty()) {
        desc.lights.push_back(LightDesc{c.from, Vec3(1.0f), false});  // a light at the camera
    }
}

PreparedScene PrepareScene(const SceneSettings& options) {
    PreparedScene out;
    auto t0 = std::chrono::steady_clock::now();
    out.desc = LoadScene(options.scenePath);
    out.loadSeconds = Since(t0);
    ApplyViewOptions(options, out.desc);
    if (options.scale != 1.0 || options.translate != DVec3(0.0)) {
        TransformScene(out.desc, options.scale, options.translate);
    }
    t0 = std::chrono::steady_clock::now();
    BuildOptions build;
    build.twoSided = options.twoSided;
    out.scene = BuildScene(out.desc, build);
    out.buildSeconds = Since(t0);
    if (out.scene.nDegenerate > 0) {
        out.warnings.push_back(std::to_string(out.scene.nDegenerate) +
                               " zero-area or zero-size primitives left out of the structures");
    }
    return out;
}

}  // namespace setmpi
