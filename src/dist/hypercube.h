// The d-cube of 2^d nodes (the Intel iPSC's topology): node a and node b are neighbours when
// they differ in one bit. E-cube routing sends a message across the lowest differing bit
// first, so every path is a shortest one and the same for the same pair.
#pragma once

#include <cstdint>

#include "common/util/check.h"

namespace setmpi {

inline bool IsPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

// d for 2^d nodes.
inline int CubeDimension(int n) {
    int d = 0;
    while ((1 << d) < n) ++d;
    return d;
}

// The neighbour a message from `at` to `to` crosses to next (at != to).
inline int NextHop(int at, int to) {
    DCHECK_NE(at, to);
    const unsigned diff = unsigned(at ^ to);
    return at ^ int(diff & (~diff + 1u));
}

inline int Distance(int a, int b) { return __builtin_popcount(unsigned(a ^ b)); }

// The dimension (bit) of the link between neighbours a and b.
inline int LinkDimension(int a, int b) { return __builtin_ctz(unsigned(a ^ b)); }

}  // namespace setmpi
