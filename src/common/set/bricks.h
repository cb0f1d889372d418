// SET's cells gathered into bricks: the fast walk of the default `--walk bricks`.
//
// The slice walk of 5.4.3 pays for every slice a ray crosses, and a scene of n objects has up
// to 6n slices. The bricks group the slices' contents by where they are: a two-level grid of
// boxes over the structure's box (a coarse grid, and in each coarse box a finer one sized to
// what lies there), each box listing the extent faces (the slice entries) inside it, by axis
// and side. A ray walks the boxes it passes through, in order, and in each box reads only the
// faces of the slices it can enter an extent through: a ray moving up an axis enters an
// extent only through the extent's lower face on that axis (through its upper face moving
// down). Empty boxes are the blank volumes of 5.5.3, skipped at the cost of one step.
#pragma once

#include <cstdint>
#include <vector>

#include "common/geometry/geometry.h"
#include "common/set/face_block.h"
#include "common/set/extent_pieces.h"
#include "common/set/marks.h"
#include "common/set/structure.h"

namespace setmpi {

// A uniform 3-D grid of boxes.
struct BoxGrid {
    // Plain arrays: glm's vec3 indexing by a variable is a switch, at every step of a walk.
    float lo[3] = {0, 0, 0}, size[3] = {1, 1, 1}, invSize[3] = {1, 1, 1};
    uint32_t n[3] = {1, 1, 1};
    size_t NumBoxes() const { return size_t(n[0]) * n[1] * n[2]; }
    size_t Index(const uint32_t i[3]) const { return (size_t(i[2]) * n[1] + i[1]) * n[0] + i[0]; }
    // The clamped range of boxes along axis a overlapping [lo, hi].
    void Range(int a, float lo, float hi, uint32_t& i0, uint32_t& i1) const {
        CellGrid::Range(lo, hi, this->lo[a], invSize[a], n[a], i0, i1);
    }
};

struct BrickIndex {
    BoxGrid coarse;
    struct Fine {
        BoxGrid grid;          // over the coarse box
        uint32_t firstBox;     // its boxes' index in the fine numbering
        QuantAxis quant[3];    // the frame its lists' rectangles are quantized on (FaceBlock)
    };
    std::vector<Fine> fine;          // per coarse box
    std::vector<uint32_t> start;     // kFaceKinds * fine boxes + 1 offsets into blocks
    std::vector<FaceBlock> blocks;   // box by box, kind by kind, in the readers' order
    size_t nRecords = 0;             // real (not padding) lanes of the blocks
    // A face is listed in every box it reaches grown by `margin` in all three axes. The walk
    // may use the bricks only while its point tolerance plus the rounding of its box steps
    // stays below the margin (rays from far outside the scene take the slice walk).
    float margin = 0;
    float facesPerFineBox = 0;  // the sizing it was built with (BrickSizing), for the statistics
    // The lists' offsets and blocks where the walks read them: the vectors above, or the same
    // arrays in memory that the ranks of one machine share (the cached scheme's PUs hold one
    // copy per machine, not per rank: ShareExternal; the vectors then stay empty).
    const uint32_t* StartData() const { return external_.start ? external_.start : start.data(); }
    const FaceBlock* BlockData() const { return external_.start ? external_.blocks : blocks.data(); }
    size_t NumStart() const { return external_.start ? external_.nStart : start.size(); }
    size_t NumBlocks() const { return external_.start ? external_.nBlocks : blocks.size(); }
    bool HasBoxes() const { return NumStart() != 0; }
    // Reads start and blocks from memory the caller keeps alive and unchanged while the index
    // is walked.
    void ShareExternal(const uint32_t* s, size_t nStart, const FaceBlock* b, size_t nBlocks) {
        start.clear();
        blocks.clear();
        external_ = External{s, b, nStart, nBlocks};
    }
    // Everything the index holds, its external arrays included: what a rank keeps and walks.
    size_t Bytes() const {
        return sizeof(*this) + fine.size() * sizeof(Fine) + NumStart() * sizeof(uint32_t) +
               NumBlocks() * sizeof(FaceBlock);
    }
    // The coarse box whose fine grid holds fine box `box`.
    const Fine& FineOf(size_t box) const {
        size_t lo = 0, hi = fine.size();  // fine[lo].firstBox <= box < fine[hi].firstBox
        while (hi - lo > 1) {
            const size_t mid = (lo + hi) / 2;
            (fine[mid].firstBox <= box ? lo : hi) = mid;
        }
        return fine[lo];
    }
    // The records of list `slot` (kFaceKinds * fine box + kind), in order, with their
    // rectangles as the walks test them (quantized outward).
    std::vector<FaceRecord> List(size_t slot) const {
        std::vector<FaceRecord> list;
        const uint32_t* st = StartData();
        const FaceBlock* bl = BlockData();
        const Fine& f = FineOf(slot / kFaceKinds);
        const int a = int(slot % kFaceKinds) / 2;
        for (uint32_t b = st[slot]; b < st[slot + 1]; ++b) {
            for (int l = 0; l < kBlockLanes; ++l) {
                if (bl[b].Real(l)) list.push_back(bl[b].Record(l, f.quant[AxisU(a)], f.quant[AxisV(a)]));
            }
        }
        return list;
    }

private:
    struct External {
        const uint32_t* start = nullptr;
        const FaceBlock* blocks = nullptr;
        size_t nStart = 0, nBlocks = 0;
    };
    External external_;
};

// Faces per coarse box and per fine box aimed at by the sizing, and the fine grid's bound
// per side (tuning constants, measured by scripts/bench/bench-primary: fewer boxes mean longer
// lists, more boxes more steps).
struct BrickSizing {
    double facesPerCoarseBox = 256.0;
    double facesPerFineBox = 6.0;
    uint32_t maxFinePerSide = 16;
};
// The default, best on most SPD scenes; and a finer coarse grid for scenes whose detail is
// concentrated in a small part of the box (tree: 1.5x faster with it, the others 5-10% slower).
constexpr BrickSizing kBrickSizingCoarse{256.0, 6.0, 16};
constexpr BrickSizing kBrickSizingFine{64.0, 6.0, 32};
// On large scenes (kLargeScenePieces, set/extent_pieces.h) --set-budget auto gives the bricks
// fine boxes of four times the faces (each face in fewer boxes: a quarter to a third less
// memory, as fast there; docs/results/bench-scale.md).
// And on such scenes the one process's whole structure keeps within this many bytes a
// primitive (BuildBrickIndexWithin from that sizing): spheres' cubical extents reach more
// boxes than triangles' and take larger boxes to fit.
constexpr uint64_t kAutoBytesPerPrim = 300;
// The sizing of `grid` (kCoarse or kFine) over nPieces pieces, as --set-budget says; with a
// byte budget the start of BuildBrickIndexWithin's search. The one process and the AUs alike.
BrickSizing SizingFor(const SetOptions& options, size_t nPieces, BrickGrid grid);
// The margin relative to the scene size.
constexpr float kBrickMarginRel = 2e-4f;

// One face of an extent piece, as the bricks list it; kind = 2 * axis + (upper face ? 1 : 0).
struct BrickFace {
    FaceRecord record;
    uint32_t kind = 0;
    int Axis() const { return int(kind / 2); }
};

// The six faces of every piece (ExtentPieces), piece by piece.
std::vector<BrickFace> ExtentFaces(const std::vector<ExtentPiece>& pieces);

// Over the given faces (all of a structure's, or an auxiliary unit's share), inside `box`
// (the structure's box, whatever the share) with the margin of a structure of size `scale`,
// on `threads` threads (the same index for any number).
BrickIndex BuildBrickIndex(const std::vector<BrickFace>& faces, const Aabb& box, float scale,
                           const BrickSizing& sizing = kBrickSizingCoarse, int threads = 1);
// Over the faces of the objects' extent pieces (ExtentFaces' faces, without making them).
BrickIndex BuildBrickIndex(const std::vector<ExtentPiece>& pieces, const Aabb& box, float scale,
                           const BrickSizing& sizing = kBrickSizingCoarse, int threads = 1);
// The same with the fine boxes' faces doubled from sizing's until the index weighs at most
// budgetBytes (counted before it is filled), or up to kMaxFacesPerFineBox: larger boxes list
// a face in fewer of them, and their lists grow longer.
constexpr double kMaxFacesPerFineBox = 96.0;
BrickIndex BuildBrickIndexWithin(const std::vector<ExtentPiece>& pieces, const Aabb& box,
                                 float scale, const BrickSizing& sizing, size_t budgetBytes,
                                 int threads = 1);

}  // namespace setmpi
