// --scale and --translate: the whole scene (geometry, camera, lights) moved at load, in double,
// for numerical stress tests (a file rewritten with %g would lose the scene to rounding).
#pragma once

#include "common/geometry/scene_desc.h"

namespace setmpi {

// Every point x becomes scale * x + translate; radii and hither scale by |scale| > 0.
void TransformScene(SceneDesc& desc, double scale, const DVec3& translate);

}  // namespace setmpi
