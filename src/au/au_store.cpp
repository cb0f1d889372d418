#include "au/au_store.h"

#include <algorithm>

namespace setmpi {

AuStore::AuStore(std::vector<BrickFace> faces, const Aabb& box, float scale,
                 const BrickSizing& sizing)
    : nFaces_(faces.size()), scale_(scale) {
    faceBox_ = setmpi::FaceBox(faces, scale);
    // The bricks over the faces' box within the structure's box (the same box for every unit
    // would make each walk the ray's whole path through the scene).
    Aabb grid{glm::max(faceBox_.lo, box.lo), glm::min(faceBox_.hi, box.hi)};
    if (!faces.empty()) bricks_ = BuildBrickIndex(faces, grid, scale, sizing);
    for (const BrickFace& f : faces) byKind_[f.kind].push_back(f.record);
    for (auto& list : byKind_) {
        std::sort(list.begin(), list.end(), [](const FaceRecord& p, const FaceRecord& q) {
            return p.pos != q.pos ? p.pos < q.pos : p.primId < q.primId;
        });
    }
}

size_t AuStore::Bytes() const {
    size_t b = bricks_.Bytes();
    for (const auto& list : byKind_) b += list.size() * sizeof(FaceRecord);
    return b;
}

void AuStore::Collect(const SetRayFrame& frame, float ta, float tb, bool bricks,
                      std::vector<Candidate>& out, AuCounters& counters) const {
    ++counters.requests;
    const size_t before = out.size();
    if (nFaces_ == 0) return;
    if (bricks) {
        CollectFromBoxes(bricks_, BrickContents{bricks_.start.data(), bricks_.blocks.data()},
                         faceBox_, frame, ta, tb, out, counters, slices_.On() ? &slices_ : nullptr);
    } else {
        // Face by face over the slices the window crosses: the slice walk's test (the
        // crossing point within the tolerance of the face) without its cells.
        const float o[3] = {frame.o.x, frame.o.y, frame.o.z};
        const float d[3] = {frame.d.x, frame.d.y, frame.d.z};
        const float tFrom = ta - frame.Tolerance(ta);
        for (int a = 0; a < 3; ++a) {
            if (d[a] == 0.0f) continue;
            const int u = AxisU(a), v = AxisV(a);
            const std::vector<FaceRecord>& list = byKind_[2 * a + (d[a] > 0.0f ? 0 : 1)];
            const float p0 = o[a] + tFrom * d[a], p1 = o[a] + tb * d[a];
            const float slack = 2.0f * frame.Tolerance(tb);
            const float lo = std::min(p0, p1) - slack, hi = std::max(p0, p1) + slack;
            auto it = std::lower_bound(list.begin(), list.end(), lo,
                                       [](const FaceRecord& r, float x) { return r.pos < x; });
            for (; it != list.end() && it->pos <= hi; ++it) {
                ++counters.steps;
                const float t = (it->pos - o[a]) / d[a];
                if (t < tFrom || t > tb) continue;
                const float pu = o[u] + t * d[u], pv = o[v] + t * d[v];
                const float e = frame.Tolerance(t);
                if (pu + e < it->u0 || pu - e > it->u1 || pv + e < it->v0 || pv - e > it->v1) {
                    ++counters.rejected;
                    continue;
                }
                out.push_back(Candidate{it->primId, t});
                if (slices_.On()) slices_.Count(a, it->pos);
            }
        }
    }
    counters.candidates += out.size() - before;
}

}  // namespace setmpi
