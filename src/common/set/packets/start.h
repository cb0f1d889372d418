// The start of a packet's rays (set/packets/tracer_packets.cpp): BeginSetRay for all lanes at once.
#pragma once

#include <cstddef>

#include "common/geometry/geometry.h"
#include "common/set/packets/lanes.h"
#include "common/set/packets/walk.h"
#include "common/set/ray_frame.h"

namespace setmpi {

// BeginSetRay (set/ray_frame.h) for a packet's rays at once, lane by lane the same float
// operations, so every ray starts as it would alone: its box interval [tStart, tEnd] where
// `inBox`, and whether it starts outside the box. Lanes from n on are left out.
struct PacketStart {
    Lanes tStart, tEnd;
    LaneMask inBox = 0, startsOutside = 0;
};

inline PacketStart BeginPacketRays(const Ray* rays, size_t n, const Aabb& box, float scale,
                                   RayPacket& p) {
    alignas(64) float tmin[kPacketRays] = {}, tmax[kPacketRays] = {};
    for (size_t l = 0; l < n; ++l) {
        for (int x = 0; x < 3; ++x) {
            p.o[x][l] = rays[l].origin[x];
            p.d[x][l] = rays[l].dir[x];
        }
        tmin[l] = rays[l].t.min;
        tmax[l] = rays[l].t.max;
    }
    for (size_t l = n; l < size_t(kPacketRays); ++l) {
        for (int x = 0; x < 3; ++x) p.d[x][l] = 1.0f;  // harmless values, left out below
    }
    const LaneMask lanes = n >= size_t(kPacketRays) ? kAllLanes : (1u << n) - 1u;
    Lanes o[3], d[3], inv[3];
    for (int x = 0; x < 3; ++x) {
        o[x] = LoadLanes(p.o[x]);
        d[x] = LoadLanes(p.d[x]);
        inv[x] = 1.0f / d[x];
        StoreLanes(p.inv[x], inv[x]);
    }
    StoreLanes(p.oMag, LaneMax(LaneMax(LaneAbs(o[0]), LaneAbs(o[1])), LaneAbs(o[2])));
    p.scale = scale;
    const Lanes wMin = LoadLanes(tmin) - p.Tolerance(LoadLanes(tmin));
    const Lanes wMax = LoadLanes(tmax) + p.Tolerance(LoadLanes(tmax));
    // IntersectBox: its slab test, with its comparisons.
    Lanes t0 = wMin, t1 = wMax;
    LaneMask miss = 0;
    for (int x = 0; x < 3; ++x) {
        const Lanes lo = Splat(box.lo[x]), hi = Splat(box.hi[x]);
        const LaneBools parallel = LaneAbs(inv[x]) == kInf;
        miss |= Bits(parallel & ((o[x] < lo) | (o[x] > hi)));
        const Lanes tNear = (lo - o[x]) * inv[x], tFar = (hi - o[x]) * inv[x];
        const LaneBools swap = tNear > tFar;
        const Lanes n0 = swap ? tFar : tNear;
        const Lanes f0 = (swap ? tNear : tFar) * (1 + 2 * Gamma(3));
        t0 = parallel ? t0 : (n0 > t0 ? n0 : t0);
        t1 = parallel ? t1 : (f0 < t1 ? f0 : t1);
        miss |= Bits(t0 > t1);
    }
    PacketStart s;
    s.tStart = t0;
    s.tEnd = t1;
    s.inBox = lanes & ~miss;
    const Lanes tol0 = 2.0f * p.Tolerance(wMin);
    LaneBools outside = LaneAbs(wMin) == kInf;  // isfinite(wMin) is false: never outside
    outside = ~outside & ~(wMin != wMin);
    LaneBools off = LaneBools{} != 0;
    for (int x = 0; x < 3; ++x) {
        const Lanes p0 = o[x] + wMin * d[x];
        off |= (p0 < box.lo[x] - tol0) | (p0 > box.hi[x] + tol0);
    }
    s.startsOutside = Bits(outside & off) & s.inBox;
    return s;
}

}  // namespace setmpi
