// What the accelerator factory (factory/accel_factory.h) takes of the command line: which
// structure, its settings, and the memory bound its size estimate is checked against.
#pragma once

#include <cstdint>

#include "common/accel/octree_options.h"
#include "common/set/set_options.h"

namespace setmpi {

enum class AccelKind { kSet, kOctree, kClassical, kSetOctree };

struct AccelSettings {
    AccelKind kind = AccelKind::kSet;
    SetOptions set;
    OctreeOptions octree;
    // --accel set-octree (8.4): the octree splits while a node holds more than this many
    // objects (its height and smallest voxel are the octree's).
    int setOctreeBucket = 512;
    uint64_t maxMemoryBytes = 0;  // the octree's estimate stops counting above this
};

}  // namespace setmpi
