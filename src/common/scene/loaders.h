// Scene loaders: NFF (all of NFF.TXT, read by tokens) and Wavefront OBJ (+ .mtl, through
// tinyobjloader). Both throw InputError naming the file and line of the first problem.
#pragma once

#include <string>
#include <string_view>

#include "common/geometry/scene_desc.h"

namespace setmpi {

// Parses NFF text; `name` is used in messages. Throws InputError.
SceneDesc ParseNff(std::string_view text, const std::string& name);
SceneDesc LoadNff(const std::string& path);
SceneDesc LoadObj(const std::string& path);
// By extension (.nff or .obj, case-insensitive).
SceneDesc LoadScene(const std::string& path);

}  // namespace setmpi
