// SetTracer's packets: up to 16 rays that move the same way along one axis walk the bricks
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

// A packet of fewer rays than this costs more than their walks alone.
constexpr int kMinPacketRays = 4;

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
        IntersectPacket(rays + i, std::min(n - i, size_t(kPacketRays)), ctx, hits + i);
    }
}

void SetTracer::IntersectPacket(const Ray* rays, size_t n, TraceContext& ctx, Hit* hits) const {
    SetRayFrame frames[kPacketRays];
    LaneMask usable = 0;  // in the box, and within the bricks' margin (as Trace decides)
    float sum[3] = {0.0f, 0.0f, 0.0f};
    for (size_t l = 0; l < n; ++l) {
        hits[l] = Hit{};
        SetRayFrame& f = frames[l];
        if (!BeginSetRay(rays[l], set_.Box(), set_.Scale(), f)) continue;
        if (!(3.0f * f.Tolerance(f.tEnd) <= bricks_.margin)) continue;
        usable |= 1u << l;
        sum[0] += f.d.x;
        sum[1] += f.d.y;
        sum[2] += f.d.z;
    }
    // The packet's axis: the one its rays move along most, and the rays moving its way.
    int a = 0;
    for (int x = 1; x < 3; ++x) {
        if (std::abs(sum[x]) > std::abs(sum[a])) a = x;
    }
    LaneMask packet = 0;
    for (LaneMask m = usable; m != 0; m &= m - 1) {
        const int l = __builtin_ctz(m);
        const float da = frames[l].d[a], ia = frames[l].inv[a];
        if (da * sum[a] > 0.0f && std::isfinite(ia)) packet |= 1u << l;
    }
    if (__builtin_popcount(packet) < kMinPacketRays) packet = 0;
    for (size_t l = 0; l < n; ++l) {
        if ((packet >> l) & 1u) continue;
        hits[l] = SetTracer::Intersect(rays[l], ctx);  // counts the ray, in the box or not
    }
    if (packet == 0) return;

    ctx.NextPacket();
    RayPacket p{};
    p.scale = set_.Scale();
    float tEndSlack[kPacketRays];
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
        p.limit[l] = std::min(tEndSlack[l], hits[l].t + frames[l].Tolerance(hits[l].t));
    };
    for (LaneMask m = packet; m != 0; m &= m - 1) {
        const int l = __builtin_ctz(m);
        const SetRayFrame& f = frames[l];
        ++ctx.counters.rays;
        for (int x = 0; x < 3; ++x) {
            p.o[x][l] = f.o[x];
            p.d[x][l] = f.d[x];
            p.inv[x][l] = f.inv[x];
        }
        p.oMag[l] = f.oMag;
        p.tMin[l] = f.tStart - f.Tolerance(f.tStart);
        tEndSlack[l] = f.tEnd + f.Tolerance(f.tEnd);
        p.limit[l] = tEndSlack[l];
        p.tol[l] = f.Tolerance(std::max(std::abs(p.tMin[l]), tEndSlack[l]));
        // The Initial_List, as Trace takes it (none for a ray from outside the box).
        if (!f.startsOutside) {
            locator_->ForEachContaining(f.o + f.tStart * f.d, f.Tolerance(f.tStart),
                                        [&](uint32_t id) { test(l, id); });
        }
    }
    p.live = packet;
    WalkPacket(bricks_, p, a, [&](int l, uint32_t id, float) { test(l, id); },
               ctx.counters.steps, ctx.counters.rejectedByFace);
}

}  // namespace setmpi
