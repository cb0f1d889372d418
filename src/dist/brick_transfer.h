// SET's bricks (set/bricks.h) as bytes: what a PU of the cached scheme receives at the set-up
// and walks itself, the same index the single process builds.
#pragma once

#include <vector>

#include "common/set/bricks.h"
#include "common/set/set_options.h"

namespace setmpi {

std::vector<char> PackBricks(const BrickIndex& bricks, BrickGrid chosenGrid);
// Throws std::runtime_error on bytes that are not a whole packed index.
BrickIndex UnpackBricks(const std::vector<char>& bytes, BrickGrid& chosenGrid);

// The index without its two large arrays (start and blocks), which travel apart (into memory
// the ranks of a machine share) and are attached with BrickIndex::ShareExternal.
std::vector<char> PackBrickLayout(const BrickIndex& bricks, BrickGrid chosenGrid);
BrickIndex UnpackBrickLayout(const std::vector<char>& bytes, BrickGrid& chosenGrid,
                             size_t& nStart, size_t& nBlocks);

}  // namespace setmpi
