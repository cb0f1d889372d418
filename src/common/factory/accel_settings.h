// What the accelerator factory (factory/accel_factory.h) takes of the command line: which
// structure, its settings, and the memory bound its size estimate is checked against.
#pragma once

#include <cstdint>

#include "common/accel/octree_options.h"
#include "common/set/set_options.h"

namespace setmpi {

enum class AccelKind { kSet, kOctree, kClassical };

struct AccelSettings {
    AccelKind kind = AccelKind::kSet;
    SetOptions set;
    OctreeOptions octree;
    uint64_t maxMemoryBytes = 0;  // the octree's estimate stops counting above this
};

}  // namespace setmpi
