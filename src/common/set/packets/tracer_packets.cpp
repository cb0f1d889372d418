// SetTracer's packets: up to kPacketRays rays (16 with AVX-512) that move the same way along
// one axis walk the bricks
// together (set/packets/walk.h). Each ray starts as SetTracer::Trace starts it (its frame, its
// Initial_List), so the argument of set/tracer.cpp and the packet walk's own make the hits
// those of brute force; rays the packet cannot take walk alone.
#include <algorithm>
#include <cmath>

#include "common/set/packets/start.h"
#include "common/set/packets/walk.h"
#include "common/geometry/primitives.h"
#include "common/set/tracer.h"

namespace setmpi {

namespace {

// The packet mailbox keeps a ray's bit in 16 (TraceContext::FirstInPacket).
static_assert(kPacketRays <= 16);
// A packet of fewer rays than this costs more than their walks alone.
constexpr int kMinPacketRays = kPacketRays / 4 > 2 ? kPacketRays / 4 : 2;

}  // namespace

bool SetTracer::TracesPackets() const {
    return set_.Options().packets && set_.Options().walk == SetWalk::kBricks && !marks_.Any() &&
           bricks_.HasBoxes();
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
