// How the octree (Glassner 1984) is built: its settings, apart from octree.h so that the
// accelerator factory's settings and the command line name them without the tree.
#pragma once

namespace setmpi {

// The three recursion controls of section 7.9. The defaults come from 512x512 primary rays,
// one thread, on twelve SPD scenes (balls, gears, lattice, mount, rings, teapot, tetra, tree at
// size 3; balls_5, mount_8, tetra_8, teapot_12), heights 8..12 x buckets 4..16: height 10 and
// bucket 8 were the fastest in total (1.8 s for the twelve; bucket 16 ties on time with 1.3-2x
// the tests per ray). Height 8, the dissertation's largest, is 2.5x slower on tree and 1.3x on
// balls_5 (141 and 105 tests per ray instead of 16 and 11): their large ground polygons make the
// root cube far larger than the detail. Heights above 10 only add memory. Buckets of 4-5 (the
// dissertation used 2, 3, 5) take 2-50x the memory and are 10-40% slower. The minimum voxel (a
// fraction of the root edge) is kept small, as in 7.9, so that height and bucket size control
// the recursion: 1e-4 binds only above height 13.
struct OctreeOptions {
    int maxHeight = 10;              // 0: a single leaf holding every object
    int bucketSize = 8;              // a node with more objects than this is split
    float minVoxelFraction = 1e-4f;  // no node with an edge at or below this fraction is split
};

// The largest maxHeight accepted; deeper trees cannot be told apart in float at 2^-20 anyway.
constexpr int kMaxOctreeHeight = 20;

}  // namespace setmpi
