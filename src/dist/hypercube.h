// The d-cube of 2^d nodes (the Intel iPSC's topology): node a and node b are neighbours when
// they differ in one bit. E-cube routing sends a message across the lowest differing bit
// first, so every path is a shortest one and the same for the same pair.
#pragma once

#include <cstdint>
#include <vector>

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

// The ranks a message from `from` to `to` passes through on its e-cube route, in order,
// neither end included: a rank waiting on `from` may be held up by any of them.
inline std::vector<int> EcubeVia(int from, int to) {
    std::vector<int> via;
    for (int at = from; at != to;) {
        at = NextHop(at, to);
        if (at != to) via.push_back(at);
    }
    return via;
}

inline int Distance(int a, int b) { return __builtin_popcount(unsigned(a ^ b)); }

// The dimension (bit) of the link between neighbours a and b.
inline int LinkDimension(int a, int b) { return __builtin_ctz(unsigned(a ^ b)); }

}  // namespace setmpi
