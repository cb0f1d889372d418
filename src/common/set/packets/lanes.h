// The rays of a packet (set/packets/walk.h) as lanes of one vector value: GCC's vector extension,
// as wide as the build's widest vector registers, since a packet wider than them spills:
// 16 floats with AVX-512, 8 with AVX, 4 with SSE2 only. Each lane gets the IEEE operation a
// scalar would (no fused multiply-add: the build has -ffp-contract=off), so a packet
// computes what its rays alone compute, whatever its width.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__AVX512F__) || defined(__AVX__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "common/geometry/geometry.h"

// These are inline functions of one binary: the calling convention of a wide vector on a
// build without the registers for it (which GCC warns changes) never crosses a library.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace setmpi {

#if defined(__AVX512F__)
constexpr int kPacketRays = 16;
#elif defined(__AVX__)
constexpr int kPacketRays = 8;
#else
constexpr int kPacketRays = 4;
#endif
using LaneMask = uint32_t;  // bit l: the packet's ray l
constexpr LaneMask kAllLanes = (1u << kPacketRays) - 1u;

typedef float Lanes __attribute__((vector_size(4 * kPacketRays)));
typedef int32_t LaneBools __attribute__((vector_size(4 * kPacketRays)));

inline Lanes LoadLanes(const float* p) {
    Lanes v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void StoreLanes(float* p, const Lanes& v) { std::memcpy(p, &v, sizeof v); }
inline Lanes Splat(float x) { return Lanes{} + x; }
inline Lanes LaneMin(Lanes a, Lanes b) { return a < b ? a : b; }
inline Lanes LaneMax(Lanes a, Lanes b) { return a > b ? a : b; }
// The sign bit cleared, as std::abs does (-0 too).
inline Lanes LaneAbs(Lanes a) {
    return reinterpret_cast<Lanes>(reinterpret_cast<LaneBools>(a) & 0x7fffffff);
}

// The lanes of a comparison's result (all bits set where true) as a bit mask.
inline LaneMask Bits(LaneBools m) {
#if defined(__AVX512F__)
    const __m512i v = reinterpret_cast<__m512i>(m);
    return LaneMask(_mm512_test_epi32_mask(v, v));
#elif defined(__AVX__)
    return LaneMask(_mm256_movemask_ps(reinterpret_cast<__m256>(m)));
#elif defined(__SSE2__)
    return LaneMask(_mm_movemask_ps(reinterpret_cast<__m128>(m)));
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
#if defined(__AVX__)
    const LaneBools bit{1, 2, 4, 8, 16, 32, 64, 128};
#else
    const LaneBools bit{1, 2, 4, 8};
#endif
    return ((LaneBools{} + int32_t(m)) & bit) != 0 ? v : Splat(x);
#endif
}

// The least (greatest) of the lanes in `m`, which is not empty: halves folded onto each other
// (not _mm512_reduce_min_ps, whose GCC 12 header warns of an uninitialised value).
template <bool kMin>
inline float Fold(Lanes v) {
    auto pick = [](Lanes a, Lanes b) { return kMin ? LaneMin(a, b) : LaneMax(a, b); };
    // Constant masks, which the compiler turns into single permutes (__builtin_shufflevector:
    // clang and GCC 12 both take it, where __builtin_shuffle is GCC only).
#if defined(__AVX512F__)
    v = pick(v, __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15,  //
                                        0, 1, 2, 3, 4, 5, 6, 7));
    v = pick(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3,  //
                                        12, 13, 14, 15, 8, 9, 10, 11));
    v = pick(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5,  //
                                        10, 11, 8, 9, 14, 15, 12, 13));
    v = pick(v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6,  //
                                        9, 8, 11, 10, 13, 12, 15, 14));
#elif defined(__AVX__)
    v = pick(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3));
    v = pick(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5));
    v = pick(v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6));
#else
    v = pick(v, __builtin_shufflevector(v, v, 2, 3, 0, 1));
    v = pick(v, __builtin_shufflevector(v, v, 1, 0, 3, 2));
#endif
    return v[0];
}
inline float MinOf(Lanes v, LaneMask m) { return Fold<true>(Outside(v, m, kInf)); }
inline float MaxOf(Lanes v, LaneMask m) { return Fold<false>(Outside(v, m, -kInf)); }

}  // namespace setmpi
