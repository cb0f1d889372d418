// The walk of a ray through a BrickIndex (set/bricks.h), as a template over what is done with
// each face the ray crosses: the single-process tracer tests the face's object at once
// (set/tracer.cpp); an auxiliary unit collects the objects of the faces a ray crosses in a
// window of t and sends them to the processor unit that asked (src/au).
//
// Correctness (on top of SetTracer::Trace's argument): an object O not in the Initial_List is
// entered after the start, through the face of its extent on the axis where the entry
// happens, and that face is a lower face when the ray moves up that axis (an upper face when
// it moves down). The walk visits the boxes the ray passes through in order (DDA steps over
// the fine grid of the current coarse box; stepping out of it is the step into the next
// coarse box, located in that box's fine grid; each box's t-range starts where the last one
// ended, so they tile [tFrom, ...) without gaps), and in each box reads every face of the
// kinds the ray can enter through whose crossing t lies in the box's closed t-range (a block
// of four at a time, which tests each record as reading it alone would; the rectangle tested
// is the face's rounded outward on its coarse box's frame, FaceBlock, which holds the face's
// within the frame, and the points a ray reads a box's lists at lie inside that frame). The
// crossing t of
// O's face lies in some box's range; at that t the ray is in that box up to the rounding of
// the boundary times, of a fine grid's outer boundary against its coarse box's side, and of
// locating the entry point in a fine grid, and the face lies within the point tolerance of
// the crossing point, so the face grown by their sum reaches into the box; faces are listed
// in every box they reach grown by the margin, and callers take this walk only while three
// times the point tolerance stays below the margin. So O's face is read, with the same crossing point and
// face test as the slice walk. The walk stops at the first box that begins beyond `limit`.
// Past the grid's edge (the box's side) the ray stays in the edge box to the end, so a face
// crossed a rounding error outside is still read.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "common/set/bricks.h"
#include "common/set/ray_frame.h"
#include "common/util/walk_log.h"

namespace setmpi {

// What reading a block of faces of one kind needs of the ray: with a the kind's axis and u, v
// the others, the ray's origin and direction on them and 1 / d[a], each in all four lanes.
struct KindRead {
    int kind, a;
#if defined(__SSE2__)
    __m128 oa, inva, ou, du, ov, dv;
#else
    float oa, inva, ou, du, ov, dv;
#endif
};

inline KindRead MakeKindRead(int kind, int a, float oa, float inva, float ou, float du, float ov,
                             float dv) {
#if defined(__SSE2__)
    return KindRead{kind, a, _mm_set1_ps(oa), _mm_set1_ps(inva), _mm_set1_ps(ou),
                    _mm_set1_ps(du), _mm_set1_ps(ov), _mm_set1_ps(dv)};
#else
    return KindRead{kind, a, oa, inva, ou, du, ov, dv};
#endif
}

// What reading one FaceBlock gives: per lane the crossing t, and as lane bit masks the lanes
// crossed in the box's range [tEnter, tLim] and the lanes whose face holds the crossing point
// (within the tolerance). The same float operations, in the same order, as reading a record
// alone: t = (pos - oa) * inva, the point oa + t * d, the tolerance frame.Tolerance(t).
struct FaceLanes {
    alignas(16) float t[kBlockLanes];
    uint32_t inRange, onFace;
};
constexpr uint8_t kLaneCount[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};

// Where the rectangles of the current coarse box's blocks of one kind are measured from
// (FaceBlock, QuantAxis): their u and v frames, in all four lanes.
struct KindFrame {
#if defined(__SSE2__)
    __m128 ulo, ustep, vlo, vstep;
    void Set(const QuantAxis& u, const QuantAxis& v) {
        ulo = _mm_set1_ps(u.lo), ustep = _mm_set1_ps(u.step);
        vlo = _mm_set1_ps(v.lo), vstep = _mm_set1_ps(v.step);
    }
#else
    QuantAxis u, v;
    void Set(const QuantAxis& qu, const QuantAxis& qv) { u = qu, v = qv; }
#endif
};

// What reading a block needs beyond the kind: the box's range of t and the tolerance's
// terms, broadcast to all four lanes once (per ray, per box, or when a visit lowers the
// limit) rather than once a block.
struct BlockRange {
#if defined(__SSE2__)
    __m128 tEnter, tLim, oMag, scale;
    void SetEnter(float t) { tEnter = _mm_set1_ps(t); }
    void SetLim(float t) { tLim = _mm_set1_ps(t); }
    explicit BlockRange(const SetRayFrame& frame)
        : tEnter(_mm_setzero_ps()), tLim(_mm_setzero_ps()), oMag(_mm_set1_ps(frame.oMag)),
          scale(_mm_set1_ps(frame.scale)) {}
#else
    float tEnter = 0, tLim = 0;
    const SetRayFrame* frame;  // its Tolerance, lane by lane
    void SetEnter(float t) { tEnter = t; }
    void SetLim(float t) { tLim = t; }
    explicit BlockRange(const SetRayFrame& f) : frame(&f) {}
#endif
};

inline void ReadFaceBlock(const FaceBlock& b, const KindRead& k, const KindFrame& q,
                          const BlockRange& r, FaceLanes& out) {
#if defined(__SSE2__)
    const __m128 pos = _mm_load_ps(b.pos);
    const __m128 t = _mm_mul_ps(_mm_sub_ps(pos, k.oa), k.inva);
    _mm_store_ps(out.t, t);
    // As the one-by-one reading: skipped when t < tEnter, beyond when t > tLim (so a NaN t
    // is in range, as it is there); padding lanes (pos NaN) never are.
    out.inRange = uint32_t(_mm_movemask_ps(_mm_and_ps(
        _mm_cmpord_ps(pos, pos), _mm_and_ps(_mm_cmpnlt_ps(t, r.tEnter), _mm_cmpngt_ps(t, r.tLim)))));
    if (out.inRange == 0) {
        out.onFace = 0;
        return;
    }
    const __m128 pu = _mm_add_ps(k.ou, _mm_mul_ps(t, k.du));
    const __m128 pv = _mm_add_ps(k.ov, _mm_mul_ps(t, k.dv));
    const __m128 absT = _mm_andnot_ps(_mm_set1_ps(-0.0f), t);
    // frame.Tolerance(t), in its order of operations.
    const __m128 e =
        _mm_mul_ps(_mm_set1_ps(kPointRel), _mm_add_ps(_mm_add_ps(r.oMag, absT), r.scale));
    // The rectangles: lo + q * step (QuantAxis::Value), u0 and u1 from one load, v0 and v1
    // from the next.
    const __m128i zero = _mm_setzero_si128();
    const __m128i qu = _mm_load_si128(reinterpret_cast<const __m128i*>(b.u0));
    const __m128i qv = _mm_load_si128(reinterpret_cast<const __m128i*>(b.v0));
    auto value = [](__m128i q, __m128 lo, __m128 step) {
        return _mm_add_ps(lo, _mm_mul_ps(_mm_cvtepi32_ps(q), step));
    };
    const __m128 u0 = value(_mm_unpacklo_epi16(qu, zero), q.ulo, q.ustep);
    const __m128 u1 = value(_mm_unpackhi_epi16(qu, zero), q.ulo, q.ustep);
    const __m128 v0 = value(_mm_unpacklo_epi16(qv, zero), q.vlo, q.vstep);
    const __m128 v1 = value(_mm_unpackhi_epi16(qv, zero), q.vlo, q.vstep);
    // "not less than" and "not greater than", as the one-by-one reading rejects a face only
    // when a comparison says it is off the face.
    const __m128 on = _mm_and_ps(
        _mm_and_ps(_mm_cmpnlt_ps(_mm_add_ps(pu, e), u0), _mm_cmpngt_ps(_mm_sub_ps(pu, e), u1)),
        _mm_and_ps(_mm_cmpnlt_ps(_mm_add_ps(pv, e), v0), _mm_cmpngt_ps(_mm_sub_ps(pv, e), v1)));
    out.onFace = uint32_t(_mm_movemask_ps(on));
#else
    out.inRange = out.onFace = 0;
    for (int l = 0; l < kBlockLanes; ++l) {
        const float t = (b.pos[l] - k.oa) * k.inva;
        out.t[l] = t;
        if (b.Real(l) && !(t < r.tEnter) && !(t > r.tLim)) out.inRange |= 1u << l;
        const float pu = k.ou + t * k.du, pv = k.ov + t * k.dv;
        const float e = r.frame->Tolerance(t);
        if (!(pu + e < q.u.Value(b.u0[l]) || pu - e > q.u.Value(b.u1[l]) ||
              pv + e < q.v.Value(b.v0[l]) || pv - e > q.v.Value(b.v1[l]))) {
            out.onFace |= 1u << l;
        }
    }
#endif
}

// Where a walk finds the faces of a box: a BrickIndex's own lists (BrickContents), or what a
// processor unit has received of an AU's (pu/cell_cache.h). Empty(box) must be true only
// for boxes without faces; Faces gives the box's blocks of faces of one kind, in the readers'
// order.
struct BrickContents {
    const uint32_t* start;
    const FaceBlock* blocks;
    bool Empty(size_t box) const { return start[kFaceKinds * box] == start[kFaceKinds * (box + 1)]; }
    void Faces(size_t box, int kind, const FaceBlock*& begin, const FaceBlock*& end) const {
        begin = blocks + start[kFaceKinds * box + size_t(kind)];
        end = blocks + start[kFaceKinds * box + size_t(kind) + 1];
    }
};

// Walks the boxes of `layout` (its coarse and fine grids) from tFrom (the first box also
// reads the faces a tolerance before it, so a face through the starting point is not missed)
// until the first box beyond `limit`, calling visit(primId, t, axis, pos, limit) for every face of
// `contents` whose rectangle the ray crosses (within the tolerance) at t <= limit; visit may
// lower `limit`, and returns true to end the walk (an any-hit query that found its hit).
// Returns whether visit ended it. Adds the boxes visited to `steps` and the faces read but
// not crossed to `rejected`.
template <typename Contents, typename Visit>
bool WalkBoxes(const BrickIndex& layout, const Contents& contents, const SetRayFrame& frame,
               float tFrom, float limit, Visit&& visit, uint64_t& steps, uint64_t& rejected,
               std::string* log) {
    const BrickIndex& bricks = layout;
    // Plain arrays: glm's vec3 indexing by a variable is a switch, in the innermost loop.
    const float o[3] = {frame.o.x, frame.o.y, frame.o.z};
    const float d[3] = {frame.d.x, frame.d.y, frame.d.z};
    const float inv[3] = {frame.inv.x, frame.inv.y, frame.inv.z};
    auto tolerance = [&](float t) { return frame.Tolerance(t); };

    // The face kinds this ray can enter through, with what reading them needs.
    KindRead reads[3];
    int nKinds = 0;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0f) continue;  // a ray parallel to the slices never crosses them
        const int u = AxisU(a), v = AxisV(a);
        reads[nKinds++] = MakeKindRead(2 * a + (d[a] > 0.0f ? 0 : 1), a, o[a], inv[a], o[u],
                                       d[u], o[v], d[v]);
    }
    const int32_t stepOf[3] = {d[0] > 0.0f ? 1 : -1, d[1] > 0.0f ? 1 : -1, d[2] > 0.0f ? 1 : -1};
    const float farSide[3] = {d[0] > 0.0f ? 1.0f : 0.0f, d[1] > 0.0f ? 1.0f : 0.0f,
                              d[2] > 0.0f ? 1.0f : 0.0f};
    // The t where the ray leaves box `k` of a grid along axis x (never, moving parallel).
    auto leave = [&](const BoxGrid& g, int32_t k, int x) {
        return d[x] == 0.0f ? kInf : (g.lo[x] + (float(k) + farSide[x]) * g.size[x] - o[x]) * inv[x];
    };
    const BoxGrid& cg = bricks.coarse;
    int32_t ci[3], fi[3];
    float tf[3];                // where the ray leaves the current fine box along each axis
    const BrickIndex::Fine* fine = nullptr;
    int32_t fineBox = 0;        // the current box's index in its fine grid
    int32_t fineStride[3] = {1, 1, 1};
    KindFrame frames[3];  // per kind read, the current coarse box's rectangle frames
    // Enters the fine grid of the current coarse box at the ray's point at t, having crossed
    // into it along axis `entered` (-1 at the start). Along that axis the point lies on the
    // side it came through, up to the rounding of the boundary time, so its fine box is the
    // first one on that side; along an axis of one box there is nothing to look up. (Range
    // gives the same box in both cases, at more cost: mount's rays enter 5 coarse boxes each,
    // 3.4 of them 1 x 1 x 1.) Along an axis other than `entered` the ray stays in its row of
    // coarse boxes, and a fine grid of one box along it has the row's sides there (both
    // grids' lo and size on that axis are the row's, bit for bit: BuildBrickIndex), so when
    // the last grid had one box along it too the ray leaves at the t it had: tf is kept (and
    // a kInf of the grid's edge with it).
    auto locateFine = [&](float t, int entered) {
        const BoxGrid* last = fine != nullptr ? &fine->grid : nullptr;
        const uint32_t c[3] = {uint32_t(ci[0]), uint32_t(ci[1]), uint32_t(ci[2])};
        fine = &bricks.fine[cg.Index(c)];
        for (int q = 0; q < nKinds; ++q) {
            frames[q].Set(fine->quant[AxisU(reads[q].a)], fine->quant[AxisV(reads[q].a)]);
        }
        const BoxGrid& g = fine->grid;
        fineStride[1] = int32_t(g.n[0]);
        fineStride[2] = int32_t(g.n[0] * g.n[1]);
        fineBox = 0;
        for (int x = 0; x < 3; ++x) {
            if (g.n[x] == 1) {
                fi[x] = 0;
                if (x == entered || last == nullptr || last->n[x] != 1) tf[x] = leave(g, 0, x);
                continue;
            }
            uint32_t k;
            if (x == entered) {
                k = stepOf[x] > 0 ? 0u : g.n[x] - 1;
            } else {
                const float p = o[x] + t * d[x];
                uint32_t unused;
                g.Range(x, p, p, k, unused);
            }
            fi[x] = int32_t(k);
            fineBox += int32_t(k) * fineStride[x];
            tf[x] = leave(g, fi[x], x);
        }
    };
    for (int x = 0; x < 3; ++x) {
        const float p = o[x] + tFrom * d[x];
        uint32_t k, unused;
        cg.Range(x, p, p, k, unused);
        ci[x] = int32_t(k);
    }
    locateFine(tFrom, -1);
    float tEnter = tFrom - tolerance(tFrom);
    BlockRange range(frame);

    // Counted here, not in the caller's counters, so they can live in registers.
    uint64_t visited = 0, nRejected = 0;
    bool stopped = false;
    const bool logging = log != nullptr;
    for (;;) {
        if (!(tEnter <= limit)) break;
        ++visited;
        // The axis whose boundary the ray meets first, where it leaves the box.
        const int x = tf[0] <= tf[1] ? (tf[0] <= tf[2] ? 0 : 2) : (tf[1] <= tf[2] ? 1 : 2);
        const float tExit = tf[x];
        const size_t box = size_t(fine->firstBox) + size_t(fineBox);
        if (logging) {
            Log(log, "  box (%d, %d, %d) fine (%d, %d, %d), t in [%.9g, %.9g]", ci[0], ci[1],
                ci[2], fi[0], fi[1], fi[2], tEnter, tExit);
        }
        // A blank box (5.5.3) costs one comparison.
        const bool blank = contents.Empty(box);
        if (!blank) range.SetEnter(tEnter);
        for (int q = blank ? nKinds : 0; q < nKinds; ++q) {
            const KindRead& k = reads[q];
            // In the order this ray crosses them (set/bricks.cpp), so the crossing t does not
            // decrease along a list (subtracting oa and multiplying by inva, rounded, are
            // monotone): stop at the first block ending beyond the box. Four records at once;
            // the faces crossed are visited in list order, and reading after a visit that
            // lowered `limit` goes on as the one-by-one reading would (stop at the first face
            // beyond it), so the faces visited and rejected are the same.
            const FaceBlock* b;
            const FaceBlock* end;
            contents.Faces(box, k.kind, b, end);
            float tLim = std::min(tExit, limit);
            range.SetLim(tLim);
            for (; b != end; ++b) {
                FaceLanes lanes;
                ReadFaceBlock(*b, k, frames[q], range, lanes);
                uint32_t pending = lanes.inRange;  // crossed within the box's range, by lane
                while (pending != 0) {
                    const uint32_t crossed = pending & lanes.onFace;
                    if (crossed == 0) {
                        nRejected += kLaneCount[pending];
                        break;
                    }
                    const int l = __builtin_ctz(crossed);
                    nRejected += kLaneCount[pending & ((1u << l) - 1u)];
                    pending &= ~((2u << l) - 1u);
                    if (logging) {
                        Log(log, "    face of %u on %c=%.9g at t=%.9g", b->primId[l],
                            kAxisName[k.a], b->pos[l], lanes.t[l]);
                    }
                    if (visit(b->primId[l], lanes.t[l], k.a, b->pos[l], limit)) {
                        stopped = true;
                        goto done;
                    }
                    if (limit < tLim) {
                        tLim = limit;
                        range.SetLim(tLim);
                        for (int m = l + 1; m < kBlockLanes; ++m) {
                            if (lanes.t[m] > tLim) pending &= ~(1u << m);
                        }
                    }
                }
                if (lanes.t[kBlockLanes - 1] > tLim) break;  // the rest is beyond too
            }
        }
        if (tExit == kInf) break;
        // Step to the next box, which the ray enters at tExit: in the fine grid, or past its
        // edge (the coarse box's side, up to rounding) into the next coarse box.
        tEnter = tExit;
        const int32_t k = fi[x] + stepOf[x];
        if (k >= 0 && k < int32_t(fine->grid.n[x])) {
            fi[x] = k;
            fineBox += stepOf[x] * fineStride[x];
            tf[x] = (fine->grid.lo[x] + (float(k) + farSide[x]) * fine->grid.size[x] - o[x]) *
                    inv[x];  // leave(fine->grid, k, x), d[x] != 0 as tf[x] was finite
            continue;
        }
        const int32_t kc = ci[x] + stepOf[x];
        if (kc < 0 || kc >= int32_t(cg.n[x])) {
            tf[x] = kInf;  // the box's side: stay in this box along x to the end
            continue;
        }
        ci[x] = kc;
        locateFine(tExit, x);
    }
done:
    steps += visited;
    rejected += nRejected;
    return stopped;
}

// The walk through a BrickIndex's own faces.
template <typename Visit>
bool WalkBrickIndex(const BrickIndex& bricks, const SetRayFrame& frame, float tFrom,
                    float limit, Visit&& visit, uint64_t& steps, uint64_t& rejected,
                    std::string* log) {
    return WalkBoxes(bricks, BrickContents{bricks.StartData(), bricks.BlockData()}, frame,
                     tFrom, limit, visit, steps, rejected, log);
}

}  // namespace setmpi
