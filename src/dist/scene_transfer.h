// The prepared scene as bytes: under mpirun the host reads and prepares the scene once and
// every other rank takes it from the host's broadcast, rather than each parsing the file (on
// an oversubscribed machine eight ranks parsing at once cost eight times one parse).
#pragma once

#include <vector>

#include "common/geometry/scene.h"

namespace setmpi {

std::vector<char> PackScene(const Scene& scene);
// Throws std::runtime_error on bytes that are not a whole packed scene.
Scene UnpackScene(const std::vector<char>& bytes);

}  // namespace setmpi
