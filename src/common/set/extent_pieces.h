// The boxes SET marks an object on: its cubical extent (5.4.2), or with the new marking
// (7.16, set/marks.h) the pieces of it a planar primitive passes through. Apart from the
// marks, which the structure uses, so that the structure and the marks do not call each
// other.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/geometry/geometry.h"

namespace setmpi {

// One box of an object's extent: the whole cubical extent, or with the new marking one of the
// pieces a planar primitive passes through. Every point of the object lies in one of its
// pieces, and every float hit point of it too (the pieces are inflated like the extents).
// Scenes of this many extent pieces or more are large: their indexes trade a little speed
// for memory (the bricks' sizing, bricks.h; the Initial_List's bins, extent_locator.h).
constexpr size_t kLargeScenePieces = 50000;

struct ExtentPiece {
    uint32_t id = 0;
    Aabb box;
};

// The pieces of every inserted object of `set`: its extent, or with `newMarking` for planar
// primitives the bounds of the primitive clipped to each box of a split of its extent into
// up to 3 x 3 x 3 boxes (the dissertation's parallelepipeds between slices, 7.16, with the
// split chosen per object so their number stays bounded), inflated like the extents.
class SetStructure;
std::vector<ExtentPiece> ExtentPieces(const SetStructure& set, bool newMarking);

}  // namespace setmpi
