// Sixteen floats as one value, for the packets of SET's brick walk (packet_walk.h): GCC's
// vector extension, which is AVX-512 where the build has it and four SSE operations where
// not. Either way each lane gets the IEEE operation a scalar would (no fused multiply-add:
// the build has -ffp-contract=off), so a packet computes what its rays alone compute.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "geometry.h"

namespace setmpi {

constexpr int kPacketRays = 16;
using LaneMask = uint32_t;  // bit l: the packet's ray l

typedef float Lanes __attribute__((vector_size(4 * kPacketRays)));
typedef int32_t LaneBools __attribute__((vector_size(4 * kPacketRays)));

inline Lanes LoadLanes(const float* p) {
    Lanes v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline Lanes Splat(float x) { return Lanes{} + x; }
inline Lanes LaneMin(Lanes a, Lanes b) { return a < b ? a : b; }
inline Lanes LaneMax(Lanes a, Lanes b) { return a > b ? a : b; }
// The sign bit cleared, as std::abs does (-0 too).
inline Lanes LaneAbs(Lanes a) {
    return reinterpret_cast<Lanes>(reinterpret_cast<LaneBools>(a) & 0x7fffffff);
}

inline LaneMask Bits(LaneBools m) {
#if defined(__AVX512F__)
    const __m512i v = reinterpret_cast<__m512i>(m);
    return LaneMask(_mm512_test_epi32_mask(v, v));
#else
    LaneMask bits = 0;
    for (int l = 0; l < kPacketRays; ++l) bits |= LaneMask(m[l] != 0) << l;
    return bits;
#endif
}
// Lanes outside `m` set to x.
inline Lanes Outside(Lanes v, LaneMask m, float x) {
#if defined(__AVX512F__)
    return reinterpret_cast<Lanes>(
        _mm512_mask_blend_ps(__mmask16(m), _mm512_set1_ps(x), reinterpret_cast<__m512>(v)));
#else
    for (int l = 0; l < kPacketRays; ++l) {
        if (!((m >> l) & 1u)) v[l] = x;
    }
    return v;
#endif
}
// The least (greatest) of the lanes in `m`, which is not empty: halves folded onto each other
// (not _mm512_reduce_min_ps, whose GCC 12 header warns of an uninitialised value).
template <bool kMin>
inline float Fold(Lanes v) {
    auto pick = [](Lanes a, Lanes b) { return kMin ? LaneMin(a, b) : LaneMax(a, b); };
    v = pick(v, __builtin_shuffle(v, LaneBools{8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7}));
    v = pick(v, __builtin_shuffle(v, LaneBools{4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11}));
    v = pick(v, __builtin_shuffle(v, LaneBools{2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13}));
    v = pick(v, __builtin_shuffle(v, LaneBools{1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14}));
    return v[0];
}
inline float MinOf(Lanes v, LaneMask m) { return Fold<true>(Outside(v, m, kInf)); }
inline float MaxOf(Lanes v, LaneMask m) { return Fold<false>(Outside(v, m, -kInf)); }

}  // namespace setmpi
