#include "dist/face_query.h"

namespace setmpi {

std::vector<BrickFace> FacesOfUnit(const std::vector<ExtentPiece>& pieces,
                                   const std::vector<float> positions[3],
                                   const SliceStorage& storage, int unit) {
    std::vector<BrickFace> out;
    for (const BrickFace& f : ExtentFaces(pieces)) {
        const int axis = f.Axis();
        const uint32_t k = SliceOfFace(positions[axis], f.record.pos);
        if (storage.AuOf(storage.Global(axis, k)) == unit) out.push_back(f);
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

}  // namespace setmpi
