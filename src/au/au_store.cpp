#include "au/au_store.h"

#include <algorithm>


namespace setmpi {

std::vector<std::vector<BrickFace>> SplitFaces(const std::vector<ExtentPiece>& pieces,
                                               const SetStructure& set,
                                               const SliceStorage& storage) {
    std::vector<std::vector<BrickFace>> out(size_t(storage.NumAus()));
    for (const BrickFace& f : ExtentFaces(pieces)) {
        const int axis = f.Axis();
        const uint32_t k = SliceOfFace(set.Positions(axis), f.record.pos);
        out[size_t(storage.AuOf(storage.Global(axis, k)))].push_back(f);
    }
    return out;
}

SliceCounter::SliceCounter(const std::vector<BrickFace>& faces, const std::vector<float> positions[3],
                           const SliceStorage& storage) {
    std::unordered_map<uint32_t, uint32_t> slotOfSlice;
    for (const BrickFace& f : faces) {
        const int axis = f.Axis();
        const uint32_t k = SliceOfFace(positions[axis], f.record.pos);
        const uint32_t g = uint32_t(storage.Global(axis, k));
        const auto [it, added] = slotOfSlice.emplace(g, uint32_t(counts_.size()));
        if (added) counts_.push_back(SliceCount{g, positions[axis][k], 0});
        slot_.emplace(Key(axis, f.record.pos), it->second);
    }
}

std::vector<SliceCount> SliceCounter::Counts() const {
    std::vector<SliceCount> out;
    for (const SliceCount& c : counts_) {
        if (c.candidates > 0) out.push_back(c);
    }
    std::sort(out.begin(), out.end(),
              [](const SliceCount& p, const SliceCount& q) { return p.slice < q.slice; });
    return out;
}

Aabb FaceBox(const std::vector<BrickFace>& faces, float scale) {
    Aabb b;  // empty
    const float margin = kBrickMarginRel * scale;
    for (const BrickFace& f : faces) {
        const int a = f.Axis(), u = AxisU(a), v = AxisV(a);
        Vec3 lo, hi;
        lo[a] = hi[a] = f.record.pos;
        lo[u] = f.record.u0, hi[u] = f.record.u1;
        lo[v] = f.record.v0, hi[v] = f.record.v1;
        b.lo = glm::min(b.lo, lo - Vec3(margin));
        b.hi = glm::max(b.hi, hi + Vec3(margin));
    }
    return b;
}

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
