// The brick walk of a packet of rays at once (`--packets`; kPacketRays rays, 16 with AVX-512,
// set/packets/lanes.h): coherent rays (a 4 x 4 tile of eye rays) pass through mostly the same
// boxes, so the packet reads each box once and tests each face it lists against all its rays
// in one vector operation, instead of every ray stepping through and reading the same boxes
// alone (set/brick_walk.h).
//
// Order: the packet's rays all move the same way along one axis a (the caller sees to it),
// so the walk goes slab by slab of the coarse grid along a, and in each coarse box slab by
// slab of its fine grid; in each such slab it reads the boxes of the rectangle (in the slab's
// other two axes) that holds every point of its rays in the slab. A ray leaves the walk once
// a slab begins beyond its limit (its nearest hit so far).
//
// Correctness (exactness against brute force; it follows the single walk's argument in
// set/brick_walk.h). Let ray r enter the extent X of the object O it hits through the face F of
// X, at the computed crossing t (F's slice position, less r's origin, times 1 / d). t lies
// within r's range [tMin, limit] (r enters X before it hits O, and limit never falls below
// the nearest hit plus the tolerance). Take the box B that holds r's exact point at t (the
// edge box where it is outside the grid): B's slab along a holds it too, so t lies in the
// slab's range of t for r widened by r's tolerance (boundary times are computed to within a
// few ulps), and the slab's rectangle, computed from r's points at that range's two ends
// (a ray's coordinates are linear in t) and widened by the tolerance, contains the point's
// other two coordinates, so B is read. F is listed in B, as the single walk's argument shows
// (the face grown by the margin reaches every box its crossing point lies in), and the packet
// tests F against r with the single walk's float operations (crossing t, the point at t, the
// tolerance, the rectangle test), so r visits O. Reading more than the single walk does (the
// rectangle's boxes that r does not pass through, faces crossed outside the box listing them)
// visits only faces r does cross (up to the outward rounding of the quantized rectangles), so
// it costs tests the mailbox catches, never a wrong hit. A face crossed outside the coarse box
// whose list is read may be rejected there (a rectangle edge beyond the box's frame is held at
// the frame's side, FaceBlock), but the crossing point lies in B, inside B's frame, where it
// is accepted.
// The widenings by the tolerance are belt and braces, which no test can see go: without them
// the slabs' ranges of t would still tile each ray's (neighbours share their computed
// boundary), and a crossing point they put one box over lies within the margin of that box,
// where its face is listed too.
// Along each kind's list the crossing t does not decrease for any ray moving that kind's way
// (the lists are in the order such rays cross them), so a list is left at the first face
// beyond the limit of every ray reading it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "common/set/brick_walk.h"
#include "common/set/packets/lanes.h"
#include "common/set/bricks.h"
#include "common/set/ray_frame.h"

namespace setmpi {

// The rays of a packet by field. Each ray's frame is its SetRayFrame (BeginSetRay).
struct alignas(64) RayPacket {
    float o[3][kPacketRays], d[3][kPacketRays], inv[3][kPacketRays];
    float oMag[kPacketRays];
    float tMin[kPacketRays];   // faces crossed before it are not read: tStart - tolerance
    float limit[kPacketRays];  // nor those beyond it; a visit lowers it
    float tol[kPacketRays];    // the point tolerance at the largest t the walk reads
    float scale = 1;
    LaneMask live = 0;         // the rays that walk
    // SetRayFrame::Tolerance: of every ray at its t, and of ray l at t.
    Lanes Tolerance(const Lanes& t) const {
        return kPointRel * ((LoadLanes(oMag) + LaneAbs(t)) + scale);
    }
    float Tolerance(int l, float t) const { return kPointRel * (oMag[l] + std::abs(t) + scale); }
};

// Walks `p`'s live rays, all moving the same way along axis `a` (d[a] != 0, 1 / d[a]
// finite), through `bricks`, calling visit(lane, primId, t) for every face a ray crosses
// (within the tolerance) at t in [tMin, limit]; visit may lower p.limit[lane]. Adds the
// boxes read (once per packet) to `steps` and the faces read but not crossed, per ray, to
// `rejected`.
template <typename Visit>
void WalkPacket(const BrickIndex& bricks, RayPacket& p, int a, Visit&& visit, uint64_t& steps,
                uint64_t& rejected) {
    const BrickContents contents{bricks.StartData(), bricks.BlockData()};
    const int u = AxisU(a), v = AxisV(a);
    LaneMask live = p.live;
    const int first = __builtin_ctz(live);
    const bool up = p.d[a][first] > 0.0f;
    const Lanes oa = LoadLanes(p.o[a]), inva = LoadLanes(p.inv[a]);
    const Lanes ou = LoadLanes(p.o[u]), du = LoadLanes(p.d[u]);
    const Lanes ov = LoadLanes(p.o[v]), dv = LoadLanes(p.d[v]);
    const Lanes tMin = LoadLanes(p.tMin), tol = LoadLanes(p.tol);
    Lanes limit = LoadLanes(p.limit);

    // Per axis, the rays that enter extents through lower faces (moving up) and upper ones.
    LaneMask upLanes[3], downLanes[3];
    for (int x = 0; x < 3; ++x) {
        const Lanes dx = LoadLanes(p.d[x]);
        upLanes[x] = Bits(dx > 0.0f) & live;
        downLanes[x] = Bits(dx < 0.0f) & live;
    }

    // Reads box `box` for the rays in `here`.
    uint64_t boxes = 0, nRejected = 0;
    auto readBox = [&](const BrickIndex::Fine& fine, size_t box, LaneMask here,
                       const Lanes& sLo, const Lanes& sHi) {
        ++boxes;
        if (contents.Empty(box)) return;
        for (int x = 0; x < 3; ++x) {
            for (int side = 0; side < 2; ++side) {
                const LaneMask lanes = here & (side == 0 ? upLanes[x] : downLanes[x]);
                if (lanes == 0) continue;
                const int xu = AxisU(x), xv = AxisV(x);
                const Lanes ox = LoadLanes(p.o[x]), invx = LoadLanes(p.inv[x]);
                const Lanes oxu = LoadLanes(p.o[xu]), dxu = LoadLanes(p.d[xu]);
                const Lanes oxv = LoadLanes(p.o[xv]), dxv = LoadLanes(p.d[xv]);
                const QuantAxis& qu = fine.quant[xu];
                const QuantAxis& qv = fine.quant[xv];
                const FaceBlock* b;
                const FaceBlock* end;
                contents.Faces(box, 2 * x + side, b, end);
                for (; b != end; ++b) {
                    // The block's four faces at once, without a branch (their operations are
                    // independent; a ray visits few faces, so branching per face mispredicts).
                    const Lanes hi = LaneMin(sHi, limit);
                    Lanes t[kBlockLanes];
                    LaneMask on[kBlockLanes], any = 0;
                    for (int f = 0; f < kBlockLanes; ++f) {
                        // The single walk's crossing t and point (ReadFaceBlock), crossed within
                        // the slab (its range for the ray) and by the limit; the rectangle test
                        // widened by the ray's largest tolerance, so it accepts at least every
                        // face the single walk's tolerance at t accepts (on the same quantized
                        // rectangle, FaceBlock).
                        t[f] = (Splat(b->pos[f]) - ox) * invx;
                        const LaneMask real = b->Real(f) ? lanes : 0u;  // padding is NaN
                        const LaneMask inRange = Bits(~(t[f] < sLo) & ~(t[f] > hi)) & real;
                        const Lanes pu = oxu + t[f] * dxu, pv = oxv + t[f] * dxv;
                        on[f] = Bits(~(pu + tol < qu.Value(b->u0[f])) &
                                     ~(pu - tol > qu.Value(b->u1[f])) &
                                     ~(pv + tol < qv.Value(b->v0[f])) &
                                     ~(pv - tol > qv.Value(b->v1[f]))) & inRange;
                        nRejected += uint64_t(__builtin_popcount(inRange & ~on[f]));
                        any |= on[f];
                    }
                    if (any != 0) {
                        for (int f = 0; f < kBlockLanes; ++f) {
                            for (LaneMask m = on[f]; m != 0; m &= m - 1) {
                                const int l = __builtin_ctz(m);
                                if (t[f][l] > p.limit[l]) continue;  // beyond a nearer hit
                                visit(l, b->primId[f], t[f][l]);
                                limit[l] = p.limit[l];
                            }
                        }
                    }
                    // Every ray reading the list is beyond its range at the block's last face:
                    // so at every later one.
                    if ((Bits(t[kBlockLanes - 1] > LaneMin(sHi, limit)) & lanes) == lanes) break;
                }
            }
        }
    };

    // The packet's range of t in a slab between the planes at `enter` and `leave` along a,
    // within [lo, hi] (the enclosing slab's): open where the slab is the grid's first or
    // last along a (a ray outside the grid stays in its edge boxes).
    auto slabRange = [&](float enter, float leave, bool openEnter, bool openLeave,
                         const Lanes& lo, const Lanes& hi, Lanes& sLo, Lanes& sHi) {
        sLo = openEnter ? lo : LaneMax((Splat(enter) - oa) * inva - tol, lo);
        sHi = openLeave ? hi : LaneMin((Splat(leave) - oa) * inva + tol, hi);
    };
    // The rectangle along u and v holding the points of the rays in `m` over [sLo, sHi].
    auto rectangle = [&](const Lanes& sLo, const Lanes& sHi, LaneMask m, float r[4]) {
        const Lanes u0 = ou + sLo * du, u1 = ou + sHi * du;
        const Lanes v0 = ov + sLo * dv, v1 = ov + sHi * dv;
        r[0] = MinOf(LaneMin(u0, u1) - tol, m);
        r[1] = MaxOf(LaneMax(u0, u1) + tol, m);
        r[2] = MinOf(LaneMin(v0, v1) - tol, m);
        r[3] = MaxOf(LaneMax(v0, v1) + tol, m);
    };

    // The first coarse slab: the one holding the earliest start along the way.
    const BoxGrid& cg = bricks.coarse;
    const int32_t nA = int32_t(cg.n[a]);
    int32_t kc = up ? nA - 1 : 0;
    for (LaneMask m = live; m != 0; m &= m - 1) {
        const int l = __builtin_ctz(m);
        uint32_t k, unused;
        const float s = p.o[a][l] + p.tMin[l] * p.d[a][l];
        cg.Range(a, s, s, k, unused);
        kc = up ? std::min(kc, int32_t(k)) : std::max(kc, int32_t(k));
    }
    const int32_t step = up ? 1 : -1;
    for (; kc >= 0 && kc < nA; kc += step) {
        const float lower = cg.lo[a] + float(kc) * cg.size[a];
        const float upper = cg.lo[a] + float(kc + 1) * cg.size[a];
        Lanes lo, hi;
        slabRange(up ? lower : upper, up ? upper : lower, up ? kc == 0 : kc == nA - 1,
                  up ? kc == nA - 1 : kc == 0, tMin, limit, lo, hi);
        live &= ~Bits(lo > limit);  // this slab and every later one begin beyond its limit
        if (live == 0) break;
        const LaneMask here = live & Bits(lo <= hi);
        if (here == 0) continue;
        float r[4];
        rectangle(lo, hi, here, r);
        // The rectangle is clipped to each coarse box widened as the rays' points are.
        const float tolMax = MaxOf(tol, here);
        uint32_t cu0, cu1, cv0, cv1;
        cg.Range(u, r[0], r[1], cu0, cu1);
        cg.Range(v, r[2], r[3], cv0, cv1);
        for (uint32_t cv = cv0; cv <= cv1; ++cv) {
            for (uint32_t cu = cu0; cu <= cu1; ++cu) {
                uint32_t ci[3];
                ci[a] = uint32_t(kc);
                ci[u] = cu;
                ci[v] = cv;
                const BrickIndex::Fine& fine = bricks.fine[cg.Index(ci)];
                const BoxGrid& g = fine.grid;
                // Not at the grid's edge, where the edge boxes hold what lies beyond.
                const float bu0 = cu == 0 ? -kInf : cg.lo[u] + float(cu) * cg.size[u] - tolMax;
                const float bu1 =
                    cu + 1 == cg.n[u] ? kInf : cg.lo[u] + float(cu + 1) * cg.size[u] + tolMax;
                const float bv0 = cv == 0 ? -kInf : cg.lo[v] + float(cv) * cg.size[v] - tolMax;
                const float bv1 =
                    cv + 1 == cg.n[v] ? kInf : cg.lo[v] + float(cv + 1) * cg.size[v] + tolMax;
                const int32_t nFine = int32_t(g.n[a]);
                for (int32_t j = up ? 0 : nFine - 1; j >= 0 && j < nFine; j += step) {
                    Lanes fLo = lo, fHi = hi;
                    LaneMask fHere = here;
                    float fr[4] = {r[0], r[1], r[2], r[3]};
                    if (nFine > 1) {
                        const float fl = g.lo[a] + float(j) * g.size[a];
                        const float fu = g.lo[a] + float(j + 1) * g.size[a];
                        slabRange(up ? fl : fu, up ? fu : fl, up ? j == 0 : j == nFine - 1,
                                  up ? j == nFine - 1 : j == 0, lo, hi, fLo, fHi);
                        fHere = here & Bits(fLo <= fHi) & ~Bits(fLo > limit);
                        if (fHere == 0) continue;
                        rectangle(fLo, fHi, fHere, fr);
                    }
                    fr[0] = std::max(fr[0], bu0);
                    fr[1] = std::min(fr[1], bu1);
                    fr[2] = std::max(fr[2], bv0);
                    fr[3] = std::min(fr[3], bv1);
                    if (!(fr[0] <= fr[1] && fr[2] <= fr[3])) continue;
                    uint32_t fu0, fu1, fv0, fv1;
                    g.Range(u, fr[0], fr[1], fu0, fu1);
                    g.Range(v, fr[2], fr[3], fv0, fv1);
                    uint32_t fi[3];
                    fi[a] = uint32_t(j);
                    for (uint32_t fv = fv0; fv <= fv1; ++fv) {
                        for (uint32_t fu = fu0; fu <= fu1; ++fu) {
                            fi[u] = fu;
                            fi[v] = fv;
                            readBox(fine, size_t(fine.firstBox) + g.Index(fi), fHere, fLo, fHi);
                        }
                    }
                }
            }
        }
    }
    steps += boxes;
    rejected += nRejected;
}

}  // namespace setmpi
