// From the scene settings to a scene ready to trace: load the file, apply the camera and light
// overrides, give OBJ meshes a camera and a light, check the view, build the float scene.
#pragma once

#include <string>
#include <vector>

#include "common/scene/scene_settings.h"
#include "common/geometry/scene.h"
#include "common/geometry/scene_desc.h"

namespace setmpi {

struct PreparedScene {
    SceneDesc desc;
    Scene scene;
    std::vector<std::string> warnings;
    double loadSeconds = 0.0;
    double buildSeconds = 0.0;
};

// Applies overrides and defaults to a loaded scene; throws UsageError for an impossible view.
void ApplyViewOptions(const SceneSettings& options, SceneDesc& desc);

PreparedScene PrepareScene(const SceneSettings& options);

}  // namespace setmpi
