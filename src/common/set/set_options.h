// How SET is built and walked (dissertation chapter 5): the structure's settings, apart from
// structure.h so that the accelerator factory's settings and the command line name them
// without the structure.
#pragma once

#include <cstddef>
#include <cstdint>

namespace setmpi {

// How the cells of a slice are sized (5.6.1).
enum class CellSizing {
    kCount,    // 5.6.1.1: a fixed N x M cells over the whole slice (the prototype)
    kFixed,    // 5.6.1.2: one cell size for all slices, from the minimum coordinate spacing
    kVarying,  // 5.6.1.3: a cell size per slice, from the objects on that slice
};

// How a ray finds the cells it crosses.
enum class SetWalk {
    kBricks,   // the slices' faces gathered into boxes (set/bricks.h): the fast default
    kSlices,   // slice by slice, as Ray_Tracer_SET (5.4.3), with the bypasses below
};

// Which grid the brick walk uses (set/bricks.h): chosen per scene by tracing a sample of rays
// through both and keeping the cheaper, or forced.
enum class BrickGrid { kAuto, kCoarse, kFine };

// Whether coherent rays walk in packets unless told (--packets): where the build's vectors
// hold 8 floats or more (AVX; the packet is as wide, set/packets/lanes.h). With SSE2 alone a packet
// holds 4 rays, which gains 0-17% on seven SPD scenes and loses 18% on lattice
// (docs/bench-primary-portable.md).
#if defined(__AVX__)
inline constexpr bool kPacketsByDefault = true;
#else
inline constexpr bool kPacketsByDefault = false;
#endif

// How much memory the brick walk's index may take (--set-budget).
enum class SetBudget {
    kAuto,   // the fastest bricks on scenes of fewer than 50,000 pieces, coarser above
    kFast,   // the fastest bricks whatever they weigh
    kBytes,  // the fastest bricks under SetOptions::budgetBytes for the whole structure
};

// How a slice keeps its cells' object lists (dissertation 8.5, --cell-store): an offset per
// cell (the prototype's array), or a quadtree over the cell grid that stops where a rectangle's
// cells are all empty or it is one cell (--cell-store list, 8.5's slice-object-lists, is the
// array with one cell a slice: --cell-size count --cells 1).
enum class CellStore : uint8_t { kArray, kQuadtree };

// How the slice walk keeps a ray from testing an object twice (--repeat-check): a stamp per
// object (the mailbox, 5.4.2), or by deleting a tested object from the ray's scratch copy of
// the lists (8.8's unmarking, set/unmark.h).
enum class RepeatCheck : uint8_t { kMailbox, kUnmark };

struct SetOptions {
    SetWalk walk = SetWalk::kBricks;
    BrickGrid brickGrid = BrickGrid::kAuto;
    uint8_t marking = 0;  // MarkingBits (set/marks.h) beyond the cubical extents
    CellSizing sizing = CellSizing::kVarying;
    int cellsU = 8, cellsV = 8;  // kCount: cells per slice along its two axes
    int maxCellsPerAxis = 64;    // kFixed, kVarying: the bound that keeps slices small
    CellStore cellStore = CellStore::kArray;
    RepeatCheck repeatCheck = RepeatCheck::kMailbox;  // the slice walk's
    bool blankBypass = true;     // 5.5.3: octree marking of blank volumes
    bool packets = kPacketsByDefault;  // brick walk: coherent rays in packets (set/packets/walk.h)
    // A column index per axis: a grid of columns across the slices, each listing the slices
    // with a face reaching into it, so a ray that stays in a column skips the slices between.
    bool emptySkip = true;
    int skipColumns = 32;  // columns per side of that grid
    SetBudget budget = SetBudget::kAuto;
    uint64_t budgetBytes = 0;  // kBytes
    // Threads the build may use (--threads); the structure is the same for any number.
    int buildThreads = 1;
    int blankMaxDepth = 14;      // of the octree over slice indices
    size_t blankNodesPerObject = 64;  // node budget of that octree, so thin wide extents
                                      // (a ground plane) cannot make it explode
    // The least scale (SetStructure::Scale) of the structure's tolerances and margins: a SET
    // over part of a scene (an octree leaf's, set/set_octree.h) takes the whole scene's, so its
    // bricks serve the rays the whole scene's would (a ray's point tolerance grows with its
    // distance from the scene's frame, not from the leaf). 0: the structure's own box.
    float minScale = 0.0f;
};

}  // namespace setmpi
