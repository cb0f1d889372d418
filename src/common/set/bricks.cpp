#include "common/set/bricks.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "common/util/check.h"
#include "common/util/parallel_for.h"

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

namespace {

// The faces the bricks list, by index: BuildBrickIndex reads them in index order (in parts,
// one a thread), so a source need not hold them.
class PieceFaceSource {
public:
    explicit PieceFaceSource(const std::vector<ExtentPiece>& pieces) : pieces_(pieces) {}
    size_t Size() const { return kFaceKinds * pieces_.size(); }
    // The i-th face: piece i / 6, kind i % 6 (kind = 2 * axis + (upper face ? 1 : 0)).
    BrickFace At(size_t i) const {
        const ExtentPiece& piece = pieces_[i / kFaceKinds];
        const uint32_t kind = uint32_t(i % kFaceKinds);
        const int a = int(kind / 2), u = AxisU(a), v = AxisV(a);
        const Aabb& x = piece.box;
        const float pos = kind % 2 ? x.hi[a] : x.lo[a];
        return BrickFace{FaceRecord{pos, x.lo[u], x.hi[u], x.lo[v], x.hi[v], piece.id}, kind};
    }

private:
    const std::vector<ExtentPiece>& pieces_;
};

class ListedFaceSource {
public:
    explicit ListedFaceSource(const std::vector<BrickFace>& faces) : faces_(faces) {}
    size_t Size() const { return faces_.size(); }
    const BrickFace& At(size_t i) const { return faces_[i]; }

private:
    const std::vector<BrickFace>& faces_;
};

// The order of a list: lower faces are read by rays moving up their axis (ascending pos),
// upper faces by rays moving down (descending pos); ties by id.
// One lane of a block as written (its rectangle quantized).
struct Lane {
    float pos;
    uint16_t u0, u1, v0, v1;
    uint32_t primId;
};

template <typename R>
bool ListOrder(bool upper, const R& p, const R& q) {
    if (p.pos != q.pos) return upper ? p.pos > q.pos : p.pos < q.pos;
    return p.primId < q.primId;
}

// The record of a face of `kind` as a lane of a list of the coarse box `fine`.
Lane Quantize(const FaceRecord& r, int kind, const BrickIndex::Fine& fine) {
    const int a = kind / 2;
    const QuantAxis& u = fine.quant[AxisU(a)];
    const QuantAxis& v = fine.quant[AxisV(a)];
    return Lane{r.pos, QuantizeLow(u, r.u0), QuantizeHigh(u, r.u1), QuantizeLow(v, r.v0),
                QuantizeHigh(v, r.v1), r.primId};
}

Lane GetLane(const FaceBlock& b, int l) {
    return Lane{b.pos[l], b.u0[l], b.u1[l], b.v0[l], b.v1[l], b.primId[l]};
}

void SetLane(FaceBlock& b, int l, const Lane& r) {
    b.pos[l] = r.pos;
    b.u0[l] = r.u0;
    b.u1[l] = r.u1;
    b.v0[l] = r.v0;
    b.v1[l] = r.v1;
    b.primId[l] = r.primId;
}

void SetPadding(FaceBlock& b, int l) {
    b.pos[l] = std::numeric_limits<float>::quiet_NaN();
    b.u0[l] = b.v0[l] = uint16_t(kQuantMax);
    b.u1[l] = b.v1[l] = 0;
    b.primId[l] = UINT32_MAX;
}

// Calls f(list) for every list (fine box and kind) the face reaches (as pass 3 of Fill does).
template <typename F>
void ForEachSlot(const BrickIndex& index, const Face& face, F&& f) {
    ForEachBox(index.coarse, face.lo, face.hi, [&](size_t c) {
        const BrickIndex::Fine& fine = index.fine[c];
        ForEachBox(fine.grid, face.lo, face.hi, [&](size_t b) {
            f(kFaceKinds * (fine.firstBox + b) + size_t(face.kind));
        });
    });
}

// A build counted but not filled: the grids, every list's length and block offsets, and each
// part's first place in each list. What it will weigh is known before a block is allocated.
struct BrickPlan {
    BrickIndex index;                             // grids and start; no blocks yet
    std::vector<std::vector<uint32_t>> partFill;  // per part, its first place in each list
    std::vector<uint32_t> length;                 // records per list
    size_t Bytes() const {
        return index.Bytes() + size_t(index.start.empty() ? 0 : index.start.back()) * sizeof(FaceBlock);
    }
};

// Every list's records are counted (Plan), then written straight into their blocks and each
// list sorted in place (Fill): no copy of the faces or of the records is held beside the
// blocks. The faces are read in parts, one a thread; a list holds its records in face order
// before the sort (part t's after part t - 1's), so the index is the same for any number of
// threads.
template <typename Source>
BrickPlan Plan(const Source& src, const Aabb& box, float scale, const BrickSizing& sizing,
               int threads) {
    BrickPlan plan;
    BrickIndex& index = plan.index;
    index.margin = kBrickMarginRel * scale;
    index.facesPerFineBox = float(sizing.facesPerFineBox);
    const float margin = index.margin;
    const size_t nFaces = src.Size();
    const Vec3 extent = glm::max(box.Extent(), Vec3(0.0f));
    index.coarse = SizeGrid(box.lo, extent, double(nFaces), sizing.facesPerCoarseBox, 256);
    const BoxGrid& cg = index.coarse;
    const size_t nCoarse = cg.NumBoxes();

    // Pass 1: faces per coarse box, which size the fine grids.
    std::vector<std::vector<uint32_t>>& partCount = plan.partFill;
    partCount.resize(static_cast<size_t>(threads));
    ParallelParts(nFaces, threads, [&](size_t b, size_t e, int t) {
        std::vector<uint32_t>& count = partCount[size_t(t)];
        count.assign(nCoarse, 0);
        for (size_t f = b; f < e; ++f) {
            const Face face = Reach(src.At(f), margin);
            ForEachBox(cg, face.lo, face.hi, [&](size_t c) { ++count[c]; });
        }
    });
    std::vector<uint32_t> coarseCount = std::move(partCount[0]);
    for (size_t t = 1; t < partCount.size(); ++t) {
        for (size_t c = 0; c < nCoarse; ++c) coarseCount[c] += partCount[t][c];
    }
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
                // The rays reading this box's lists stay within the walk's rounding (below a
                // third of the margin) of it: twice the margin of slack is plenty.
                for (int a = 0; a < 3; ++a) {
                    index.fine[c].quant[a] =
                        MakeQuantAxis(lo[a] - 2.0f * margin, lo[a] + ext[a] + 2.0f * margin);
                }
                nFine += index.fine[c].grid.NumBoxes();
            }
        }
    }
    coarseCount = {};
    const size_t nSlots = kFaceKinds * nFine;

    // Pass 2: records per list and part; then each part's first place in each list.
    ParallelParts(nFaces, threads, [&](size_t b, size_t e, int t) {
        std::vector<uint32_t>& count = partCount[size_t(t)];
        count.assign(nSlots, 0);
        for (size_t f = b; f < e; ++f) {
            ForEachSlot(index, Reach(src.At(f), margin), [&](size_t k) { ++count[k]; });
        }
    });
    plan.length.assign(nSlots, 0);
    ParallelParts(nSlots, threads, [&](size_t b, size_t e, int) {
        for (size_t k = b; k < e; ++k) {
            uint32_t at = 0;
            for (auto& count : partCount) {
                const uint32_t n = count[k];
                count[k] = at;  // now the part's first place in the list
                at += n;
            }
            plan.length[k] = at;
        }
    });
    // Packed four to a block, each list's last block padded (FaceBlock).
    index.start.assign(nSlots + 1, 0);
    size_t nRecords = 0;
    for (size_t k = 0; k < nSlots; ++k) {
        index.start[k + 1] = index.start[k] + (plan.length[k] + kBlockLanes - 1) / kBlockLanes;
        nRecords += plan.length[k];
    }
    index.nRecords = nRecords;
    // The brick layout's block offsets never decrease (an AU ships them as UnitLayout).
    for (size_t k = 0; k < nSlots; ++k) CHECK_LE(index.start[k], index.start[k + 1]);
    return plan;
}

template <typename Source>
BrickIndex Fill(const Source& src, BrickPlan plan, int threads) {
    BrickIndex index = std::move(plan.index);
    const std::vector<uint32_t>& length = plan.length;
    const size_t nSlots = length.size();
    const float margin = index.margin;
    // Touched first in order, on all the threads (the pages' faults and zeroing then spread
    // over them, rather than falling on the scattered writes below).
    index.blocks.resize(index.start.back());
    ParallelParts(index.blocks.size(), threads, [&](size_t b, size_t e, int) {
        std::memset(static_cast<void*>(index.blocks.data() + b), 0, (e - b) * sizeof(FaceBlock));
    });

    // Pass 3: every record into its list's blocks, in face order.
    ParallelParts(src.Size(), threads, [&](size_t b, size_t e, int t) {
        std::vector<uint32_t>& fill = plan.partFill[size_t(t)];
        for (size_t f = b; f < e; ++f) {
            const BrickFace bf = src.At(f);
            const Face face = Reach(bf, margin);
            // Quantized once a coarse box (the frame is the coarse box's).
            ForEachBox(index.coarse, face.lo, face.hi, [&](size_t c) {
                const BrickIndex::Fine& fine = index.fine[c];
                const Lane lane = Quantize(bf.record, int(bf.kind), fine);
                ForEachBox(fine.grid, face.lo, face.hi, [&](size_t box) {
                    const size_t k = kFaceKinds * (fine.firstBox + box) + size_t(face.kind);
                    const uint32_t j = fill[k]++;
                    SetLane(index.blocks[index.start[k] + j / kBlockLanes], int(j % kBlockLanes), lane);
                });
            });
        }
    });
    plan.partFill.clear();

    // Pass 4: each list sorted in the order the rays that read it cross its faces (a walk
    // stops at the first face beyond the box), and its last block padded.
    ParallelParts(nSlots, threads, [&](size_t b, size_t e, int) {
        std::vector<Lane> list;
        for (size_t k = b; k < e; ++k) {
            FaceBlock* blocks = index.blocks.data() + index.start[k];
            const uint32_t n = length[k];
            list.resize(n);
            for (uint32_t j = 0; j < n; ++j) list[j] = GetLane(blocks[j / kBlockLanes], int(j % kBlockLanes));
            const bool upper = (k % kFaceKinds) % 2 == 1;
            std::sort(list.begin(), list.end(), [upper](const Lane& p, const Lane& q) {
                return ListOrder(upper, p, q);
            });
            for (uint32_t j = 0; j < n; ++j) SetLane(blocks[j / kBlockLanes], int(j % kBlockLanes), list[j]);
            for (uint32_t j = n; j < (index.start[k + 1] - index.start[k]) * kBlockLanes; ++j) {
                SetPadding(blocks[j / kBlockLanes], int(j % kBlockLanes));
            }
        }
    });
    return index;
}

// Small builds are not worth a thread.
int BuildThreads(size_t nFaces, int threads) {
    return int(std::clamp<size_t>(size_t(std::max(1, threads)), 1,
                                  std::max<size_t>(1, nFaces / 4096)));
}

template <typename Source>
BrickIndex Build(const Source& src, const Aabb& box, float scale, const BrickSizing& sizing,
                 int threads) {
    threads = BuildThreads(src.Size(), threads);
    return Fill(src, Plan(src, box, scale, sizing, threads), threads);
}

}  // namespace

BrickSizing SizingFor(const SetOptions& options, size_t nPieces, BrickGrid grid) {
    BrickSizing sizing = grid == BrickGrid::kFine ? kBrickSizingFine : kBrickSizingCoarse;
    if (options.budget == SetBudget::kAuto && nPieces >= kLargeScenePieces) {
        sizing.facesPerFineBox *= 4.0;
    }
    return sizing;
}

std::vector<BrickFace> ExtentFaces(const std::vector<ExtentPiece>& pieces) {
    const PieceFaceSource src(pieces);
    std::vector<BrickFace> faces;
    faces.reserve(src.Size());
    for (size_t i = 0; i < src.Size(); ++i) faces.push_back(src.At(i));
    return faces;
}

BrickIndex BuildBrickIndex(const std::vector<ExtentPiece>& pieces, const Aabb& box, float scale,
                           const BrickSizing& sizing, int threads) {
    return Build(PieceFaceSource(pieces), box, scale, sizing, threads);
}

BrickIndex BuildBrickIndex(const std::vector<BrickFace>& faces, const Aabb& box, float scale,
                           const BrickSizing& sizing, int threads) {
    return Build(ListedFaceSource(faces), box, scale, sizing, threads);
}

BrickIndex BuildBrickIndexWithin(const std::vector<ExtentPiece>& pieces, const Aabb& box,
                                 float scale, const BrickSizing& sizing, size_t budgetBytes,
                                 int threads) {
    const PieceFaceSource src(pieces);
    threads = BuildThreads(src.Size(), threads);
    BrickSizing s = sizing;
    for (;;) {
        BrickPlan plan = Plan(src, box, scale, s, threads);
        const bool last = s.facesPerFineBox * 2.0 > kMaxFacesPerFineBox;
        if (plan.Bytes() <= budgetBytes || last) return Fill(src, std::move(plan), threads);
        s.facesPerFineBox *= 2.0;
    }
}

}  // namespace setmpi
