// Builds the accelerator the options name, and estimates its size before building it (the
// memory guard).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/accel/accel.h"
#include "common/factory/accel_settings.h"
#include "common/geometry/scene.h"
#include "common/set/structure.h"

namespace setmpi {

// What a structure reports of itself: the slice and cell counts of interface.md's statistics
// (SET; zero for the others) and further named counts.
struct StructureFacts {
    uint64_t slices[3] = {0, 0, 0};
    uint64_t duplicatesRemoved = 0;
    uint64_t cells = 0;
    uint64_t emptyCells = 0;
    std::vector<std::pair<std::string, uint64_t>> extra;
};

std::unique_ptr<Accelerator> MakeAccelerator(const Scene& scene, const AccelSettings& settings,
                                             StructureFacts& facts);

// Bytes the accelerator is expected to need (an upper-ish estimate).
size_t EstimateAcceleratorBytes(const Scene& scene, const AccelSettings& settings);

// Bytes of the scene arrays themselves.
size_t SceneBytes(const Scene& scene);

}  // namespace setmpi
