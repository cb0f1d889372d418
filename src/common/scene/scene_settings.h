// What the scene set-up (scene/setup.h) takes of the command line: the file, its transform,
// how faces count, and the camera and light overrides for framing OBJ meshes without editing
// files.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/geometry/build_options.h"
#include "common/geometry/geometry.h"

namespace setmpi {

struct LightOverride {
    DVec3 position{0.0};
    Vec3 color{1.0f};
    bool hasColor = false;
};

struct SceneSettings {
    std::string scenePath;
    double scale = 1.0;      // the whole scene scaled at load (stress tests)
    DVec3 translate{0.0};    // then moved
    TwoSided twoSided = TwoSided::kNone;
    bool spd = false;        // the SPD's 512 x 512 unless a size is given
    std::optional<int> width, height;
    std::optional<DVec3> from, at, up;
    std::optional<double> angle;
    std::vector<LightOverride> lights;
};

}  // namespace setmpi
