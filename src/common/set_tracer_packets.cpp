// SetTracer's packets: up to kPacketRays rays (16 with AVX-512) that move the same way along
// one axis walk the bricks
// together (packet_walk.h). Each ray starts as SetTracer::Trace starts it (its frame, its
// Initial_List), so the argument of set_tracer.cpp and the packet walk's own make the hits
// those of brute force; rays the packet cannot take walk alone.
#include <algorithm>
#include <cmath>

#include "packet_walk.h"
#include "primitives.h"
#include "set_tracer.h"

namespace setmpi {

namespace {

// The packet mailbox keeps a ray's bit in 16 (TraceContext::FirstInPacket).
static_assert(kPacketRays <= 16);
// A packet of fewer rays than this costs more than their walks alone.
constexpr int kMinPacketRays = kPacketRays / 4 > 2 ? kPacketRays / 4 : 2;

}  // namespace

bool SetTracer::TracesPackets() const {
    return set_.Options().packets && set_.Options().walk == SetWalk::kBricks && !marks_.Any() &&
           !bricks_.start.empty();
}

void SetTracer::IntersectMany(const Ray* rays, size_t n, TraceContext& ctx, Hit* hits) const {
    if (!TracesPackets() || ctx.walkLog != nullptr) {
        Accelerator::IntersectMany(rays, n, ctx, hits);
        return;
    }
    for (size_t i = 0; i < n; i += kPacketRays) {
        TracePacket<false>(rays + i, std::min(n - i, size_t(kPacketRays)), ctx, hits + i);
    }
}

void SetTracer::OccludedCoherent(const Ray* rays, size_t n, TraceContext& ctx,
                                 bool* occluded) const {
    if (!TracesPackets() || ctx.walkLog != nullptr) {
        Accelerator::OccludedCoherent(rays, n, ctx, occluded);
        return;
    }
    for (size_t i = 0; i < n; i += kPacketRays) {
        const size_t m = std::min(n - i, size_t(kPacketRays));
        Hit hits[kPacketRays];
        TracePacket<true>(rays + i, m, ctx, hits);
        for (size_t l = 0; l < m; ++l) occluded[i + l] = hits[l].Valid();
    }
}

namespace {

// BeginSetRay (set_ray_frame.h) for a packet's rays at once, lane by lane the same float
// operations, so every ray starts as it would alone: its box interval [tStart, tEnd] where
// `inBox`, and whether it starts outside the box. Lanes from n on are left out.
struct PacketStart {
    Lanes tStart, tEnd;
    LaneMask inBox = 0, startsOutside = 0;
};

PacketStart BeginPacketRays(const Ray* rays, size_t n, const Aabb& box, float scale,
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

}  // namespace

template <bool kAnyHit>
void SetTracer::TracePacket(const Ray* rays, size_t n, TraceContext& ctx, Hit* hits) const {
    RayPacket p;
    const PacketStart start = BeginPacketRays(rays, n, set_.Box(), set_.Scale(), p);
    // Usable as Trace decides: in the box, and within the bricks' margin.
    const LaneMask usable = start.inBox & Bits(3.0f * p.Tolerance(start.tEnd) <= bricks_.margin);
    // The packet's axis: the one its rays move along most, and the rays moving its way.
    float sum[3] = {0.0f, 0.0f, 0.0f};
    for (LaneMask m = usable; m != 0; m &= m - 1) {
        for (int x = 0; x < 3; ++x) sum[x] += p.d[x][__builtin_ctz(m)];
    }
    int a = 0;
    for (int x = 1; x < 3; ++x) {
        if (std::abs(sum[x]) > std::abs(sum[a])) a = x;
    }
    const Lanes da = LoadLanes(p.d[a]);
    LaneMask packet = usable & Bits(da * sum[a] > 0.0f) & Bits(LaneAbs(LoadLanes(p.inv[a])) < kInf);
    if (__builtin_popcount(packet) < kMinPacketRays) packet = 0;
    for (size_t l = 0; l < n; ++l) {
        hits[l] = Hit{};
        // The others alone; Trace counts the ray, in the box or not.
        if (!((packet >> l) & 1u)) Trace<kAnyHit>(rays[l], ctx, hits[l]);
    }
    if (packet == 0) return;

    ctx.NextPacket();
    ctx.counters.rays += uint64_t(__builtin_popcount(packet));
    const Lanes tMin = start.tStart - p.Tolerance(start.tStart);
    const Lanes tEndSlack = start.tEnd + p.Tolerance(start.tEnd);
    const Lanes tol = p.Tolerance(LaneMax(LaneAbs(tMin), tEndSlack));
    StoreLanes(p.tMin, tMin);
    StoreLanes(p.limit, tEndSlack);
    StoreLanes(p.tol, tol);
    auto test = [&](int l, uint32_t id) {
        if (!ctx.FirstInPacket(id, l)) {
            ++ctx.counters.avoided;
            return;
        }
        ++ctx.counters.attempted;
        float t;
        if (!IntersectPrimitive(scene_, id, rays[l], t)) return;
        ++ctx.counters.testHits;
        if (Closer(t, int32_t(id), hits[l])) hits[l] = Hit{t, int32_t(id)};
        if (kAnyHit) {
            p.limit[l] = -kInf;  // its hit is found: the ray reads nothing more
            return;
        }
        p.limit[l] = std::min(tEndSlack[l], hits[l].t + p.Tolerance(l, hits[l].t));
    };
    // The Initial_List, as Trace takes it (none for a ray from outside the box).
    for (LaneMask m = packet & ~start.startsOutside; m != 0; m &= m - 1) {
        const int l = __builtin_ctz(m);
        const float ts = start.tStart[l];
        const Vec3 o(p.o[0][l], p.o[1][l], p.o[2][l]), d(p.d[0][l], p.d[1][l], p.d[2][l]);
        locator_->ForEachContaining(o + ts * d, p.Tolerance(l, ts), [&](uint32_t id) {
            if (!(kAnyHit && hits[l].Valid())) test(l, id);
        });
        if (kAnyHit && hits[l].Valid()) packet &= ~(1u << l);
    }
    if (packet == 0) return;
    p.live = packet;
    WalkPacket(bricks_, p, a, [&](int l, uint32_t id, float) { test(l, id); },
               ctx.counters.steps, ctx.counters.rejectedByFace);
}

}  // namespace setmpi
