#include "common/set/bricks.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/util/check.h"

namespace setmpi {
namespace {

// About `count / perBox` boxes over `extent`, as cubical as it allows, at most `maxSide` a
// side. Axes of zero extent get one box.
BoxGrid SizeGrid(const Vec3& lo, const Vec3& extent, double count, double perBox,
                 uint32_t maxSide) {
    const double n = std::max(1.0, count / perBox);
    double volume = 1.0;
    int dims = 0;
    for (int a = 0; a < 3; ++a) {
        if (extent[a] > 0.0f) {
            volume *= double(extent[a]);
            ++dims;
        }
    }
    const double side = dims > 0 ? std::pow(volume / n, 1.0 / dims) : 1.0;
    BoxGrid g;
    for (int a = 0; a < 3; ++a) {
        g.lo[a] = lo[a];
        g.n[a] = extent[a] > 0.0f
                     ? uint32_t(std::clamp(std::round(double(extent[a]) / side), 1.0,
                                           double(maxSide)))
                     : 1u;
        g.size[a] = extent[a] > 0.0f ? extent[a] / float(g.n[a]) : 1.0f;
        g.invSize[a] = 1.0f / g.size[a];
    }
    return g;
}

// A face with the region it reaches: its rectangle grown by the margin in all three axes.
struct Face {
    int kind;
    FaceRecord record;
    Vec3 lo, hi;
};

Face Reach(const BrickFace& f, float margin) {
    const int axis = f.Axis(), u = AxisU(axis), v = AxisV(axis);
    const FaceRecord& r = f.record;
    Face face{int(f.kind), r, Vec3(0.0f), Vec3(0.0f)};
    face.lo[axis] = r.pos - margin;
    face.hi[axis] = r.pos + margin;
    face.lo[u] = r.u0 - margin;
    face.hi[u] = r.u1 + margin;
    face.lo[v] = r.v0 - margin;
    face.hi[v] = r.v1 + margin;
    return face;
}

template <typename F>
void ForEachBox(const BoxGrid& g, const Vec3& lo, const Vec3& hi, F&& f) {
    uint32_t r0[3], r1[3];
    for (int a = 0; a < 3; ++a) g.Range(a, lo[a], hi[a], r0[a], r1[a]);
    uint32_t i[3];
    for (i[2] = r0[2]; i[2] <= r1[2]; ++i[2]) {
        for (i[1] = r0[1]; i[1] <= r1[1]; ++i[1]) {
            for (i[0] = r0[0]; i[0] <= r1[0]; ++i[0]) f(g.Index(i));
        }
    }
}

}  // namespace

std::vector<BrickFace> ExtentFaces(const std::vector<ExtentPiece>& pieces) {
    std::vector<BrickFace> faces;
    faces.reserve(6 * pieces.size());
    for (const ExtentPiece& piece : pieces) {
        const Aabb& x = piece.box;
        for (int a = 0; a < 3; ++a) {
            const int u = AxisU(a), v = AxisV(a);
            for (int upper = 0; upper < 2; ++upper) {
                const float pos = upper ? x.hi[a] : x.lo[a];
                faces.push_back(BrickFace{FaceRecord{pos, x.lo[u], x.hi[u], x.lo[v], x.hi[v], piece.id},
                                          uint32_t(2 * a + upper)});
            }
        }
    }
    return faces;
}

BrickIndex BuildBrickIndex(const std::vector<ExtentPiece>& pieces, const Aabb& box, float scale,
                           const BrickSizing& sizing) {
    return BuildBrickIndex(ExtentFaces(pieces), box, scale, sizing);
}

BrickIndex BuildBrickIndex(const std::vector<BrickFace>& shared, const Aabb& box, float scale,
                           const BrickSizing& sizing) {
    BrickIndex index;
    index.margin = kBrickMarginRel * scale;
    std::vector<Face> faces;
    faces.reserve(shared.size());
    for (const BrickFace& f : shared) faces.push_back(Reach(f, index.margin));
    const Vec3 extent = glm::max(box.Extent(), Vec3(0.0f));
    index.coarse = SizeGrid(box.lo, extent, double(faces.size()), sizing.facesPerCoarseBox, 256);
    const BoxGrid& cg = index.coarse;
    const size_t nCoarse = cg.NumBoxes();

    // Pass 1: faces per coarse box, which size the fine grids.
    std::vector<uint32_t> coarseCount(nCoarse, 0);
    for (const Face& f : faces) ForEachBox(cg, f.lo, f.hi, [&](size_t c) { ++coarseCount[c]; });
    index.fine.resize(nCoarse);
    size_t nFine = 0;
    uint32_t i[3];
    for (i[2] = 0; i[2] < cg.n[2]; ++i[2]) {
        for (i[1] = 0; i[1] < cg.n[1]; ++i[1]) {
            for (i[0] = 0; i[0] < cg.n[0]; ++i[0]) {
                const size_t c = cg.Index(i);
                Vec3 lo, ext;
                for (int a = 0; a < 3; ++a) {
                    lo[a] = cg.lo[a] + float(i[a]) * cg.size[a];
                    ext[a] = extent[a] > 0.0f ? cg.size[a] : 0.0f;
                }
                index.fine[c].grid =
                    SizeGrid(lo, ext, double(coarseCount[c]), sizing.facesPerFineBox,
                               sizing.maxFinePerSide);
                index.fine[c].firstBox = uint32_t(nFine);
                nFine += index.fine[c].grid.NumBoxes();
            }
        }
    }
    // Passes 2 and 3: count, then place, the records of every fine box and kind.
    std::vector<uint32_t> start(kFaceKinds * nFine + 1, 0);
    std::vector<FaceRecord> records;
    std::vector<uint32_t> fill;
    for (int pass = 0; pass < 2; ++pass) {
        if (pass == 1) {
            for (size_t k = 0; k + 1 < start.size(); ++k) start[k + 1] += start[k];
            records.resize(start.back());
            fill.assign(start.begin(), start.end() - 1);
        }
        for (const Face& f : faces) {
            ForEachBox(cg, f.lo, f.hi, [&](size_t c) {
                const BrickIndex::Fine& fine = index.fine[c];
                ForEachBox(fine.grid, f.lo, f.hi, [&](size_t b) {
                    const size_t slot = kFaceKinds * (fine.firstBox + b) + size_t(f.kind);
                    if (pass == 0) {
                        ++start[slot + 1];
                    } else {
                        records[fill[slot]++] = f.record;
                    }
                });
            });
        }
    }
    // Every slot filled to where the next begins: the walks read a list as start[k]..start[k+1].
    for (size_t k = 0; k + 1 < start.size(); ++k) DCHECK_EQ(fill[k], start[k + 1]);
    CHECK_EQ(size_t(start.back()), records.size());
    // In the order the rays that read a list cross its faces, so a walk stops at the first
    // face beyond the box: lower faces are read by rays moving up their axis (ascending
    // pos), upper faces by rays moving down (descending pos); ties by id.
    for (size_t k = 0; k + 1 < start.size(); ++k) {
        const bool upper = (k % kFaceKinds) % 2 == 1;
        std::sort(records.begin() + start[k], records.begin() + start[k + 1],
                  [upper](const FaceRecord& p, const FaceRecord& q) {
                      if (p.pos != q.pos) return upper ? p.pos > q.pos : p.pos < q.pos;
                      return p.primId < q.primId;
                  });
    }
    // Packed four to a block, each list's last block padded (FaceBlock).
    index.nRecords = records.size();
    index.start.assign(start.size(), 0);
    for (size_t k = 0; k + 1 < start.size(); ++k) {
        const uint32_t n = start[k + 1] - start[k];
        index.start[k + 1] = index.start[k] + (n + kBlockLanes - 1) / kBlockLanes;
    }
    // The brick layout's block offsets never decrease (an AU ships them as UnitLayout).
    for (size_t k = 0; k + 1 < index.start.size(); ++k) {
        CHECK_LE(index.start[k], index.start[k + 1]);
    }
    index.blocks.resize(index.start.back());
    for (size_t k = 0; k + 1 < start.size(); ++k) {
        for (uint32_t i = 0; i < start[k + 1] - start[k]; i += kBlockLanes) {
            FaceBlock& b = index.blocks[index.start[k] + i / kBlockLanes];
            for (uint32_t l = 0; l < uint32_t(kBlockLanes); ++l) {
                if (start[k] + i + l < start[k + 1]) {
                    const FaceRecord& r = records[start[k] + i + l];
                    b.pos[l] = r.pos;
                    b.u0[l] = r.u0;
                    b.u1[l] = r.u1;
                    b.v0[l] = r.v0;
                    b.v1[l] = r.v1;
                    b.primId[l] = r.primId;
                } else {
                    b.pos[l] = std::numeric_limits<float>::quiet_NaN();
                    b.u0[l] = b.v0[l] = kInf;
                    b.u1[l] = b.v1[l] = -kInf;
                    b.primId[l] = UINT32_MAX;
                }
            }
        }
    }
    return index;
}

}  // namespace setmpi
