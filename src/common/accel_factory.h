// Builds the accelerator the options name, and estimates its size before building it (the
// memory guard).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "accel.h"
#include "options.h"
#include "scene.h"

namespace setmpi {

using InfoList = std::vector<std::pair<std::string, std::string>>;

std::unique_ptr<Accelerator> MakeAccelerator(const Scene& scene, const Options& options,
                                             InfoList& info);

// Bytes the accelerator is expected to need (an upper-ish estimate).
size_t EstimateAcceleratorBytes(const Scene& scene, const Options& options);

// Bytes of the scene arrays themselves.
size_t SceneBytes(const Scene& scene);

}  // namespace setmpi
