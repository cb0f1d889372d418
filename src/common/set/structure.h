// The Slicing Extent Technique (dissertation chapter 5): planes perpendicular to x, y and z at
// the objects' extents ("slices"), each cut into 2-D cells whose object lists name the objects
// whose extent has a face on that slice. Storage is kept per slice, so slices can be rebuilt
// one by one (incremental insertion, 5.9.1) and later spread over auxiliary units.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"
#include "common/set/set_options.h"

namespace setmpi {

// A slice perpendicular to `axis` is spanned by u = (axis + 1) % 3 and v = (axis + 2) % 3.
inline int AxisU(int axis) { return axis == 2 ? 0 : axis + 1; }
inline int AxisV(int axis) { return axis == 0 ? 2 : axis - 1; }

// One planar cell grid over a rectangle of a slice, in the slice's (u, v) axes, where
// u = (axis + 1) % 3 and v = (axis + 2) % 3.
struct CellGrid {
    float u0 = 0, v0 = 0;        // lower corner
    float du = 1, dv = 1;        // cell size
    float invDu = 1, invDv = 1;  // 1 / cell size
    uint32_t nu = 1, nv = 1;
    size_t NumCells() const { return size_t(nu) * size_t(nv); }
    // The clamped index range of cells overlapping [lo, hi] along u (or v). Inline: the walk
    // calls these at every slice it crosses.
    void RangeU(float lo, float hi, uint32_t& i0, uint32_t& i1) const {
        Range(lo, hi, u0, invDu, nu, i0, i1);
    }
    void RangeV(float lo, float hi, uint32_t& j0, uint32_t& j1) const {
        Range(lo, hi, v0, invDv, nv, j0, j1);
    }
    static void Range(float lo, float hi, float origin, float inv, uint32_t n, uint32_t& i0,
                      uint32_t& i1) {
        i0 = ClampedFloor((lo - origin) * inv, n - 1);
        i1 = ClampedFloor((hi - origin) * inv, n - 1);
    }
    // floor(x) clamped to [0, last], NaN to 0. The conversion truncates, which is floor for
    // the positive x it is applied to; std::floor is a library call without SSE4.1, and
    // this runs at every step of a walk.
    static uint32_t ClampedFloor(float x, uint32_t last) {
        return x > 0.0f ? (x < float(last) ? uint32_t(x) : last) : 0u;
    }
};

// nu x nv equal cells over [u0, u1] x [v0, v1].
CellGrid MakeCellGrid(float u0, float u1, float v0, float v1, uint32_t nu, uint32_t nv);

// An object on a slice: the face of its extent lying on the slice (or the section of a
// sphere's cube through its centre, for central slices).
struct SliceEntry {
    uint32_t primId = 0;
    float u0 = 0, u1 = 0, v0 = 0, v1 = 0;  // the face rectangle
    uint8_t marks = 0;                      // kEntryCentral
};
// The entry is a sphere's central slice (6.2, with --marking sphere): where the walk consults
// the sphere's Not-Sure-Hit mark; a crossing inside it is inside the extent, so a test there
// is as valid as at a face.
constexpr uint8_t kEntryCentral = 1;

// One slice with its cells; the object lists are stored contiguously (CSR).
struct Slice {
    uint8_t axis = 0;
    float position = 0;
    CellGrid grid;
    std::vector<SliceEntry> entries;  // what was marked here, kept for rebuilding
    // NumCells() + 1 offsets into ids; with the quadtree store the offsets of the non-empty
    // cells only (in cell order), which the quadtree's leaves index.
    std::vector<uint32_t> cellStart;
    std::vector<uint32_t> ids;        // object ids, cell by cell, ascending within a cell
    std::vector<uint8_t> marks;       // beside ids
    std::vector<uint32_t> entryOf;    // beside ids: the entry (face) that put the id there
    // Blank-volume boxes (5.5.3) with a face on this slice, per cell (CSR like the ids):
    // indices into SetStructure's blank boxes. Empty when the bypass is off.
    // They have a grid of their own, sized to their number, so a lookup meets few of them.
    CellGrid blankGrid;
    std::vector<uint32_t> blankStart;  // boxes whose lower face is here (entered going up)
    std::vector<uint32_t> blankIds;
    std::vector<uint32_t> blankStartDown;  // boxes whose upper face is here
    std::vector<uint32_t> blankIdsDown;
    // --cell-store quadtree: the quadtree over the cell grid (empty with the array). Node k
    // is quad[k]: a leaf (kQuadLeaf set) holds the index of a non-empty cell's offsets, or
    // kQuadEmpty; an internal node the index of its four children, which split its rectangle
    // of cells [i0, i1) x [j0, j1) at QuadSplit along u and v, in the order (low u, low v),
    // (high u, low v), (low u, high v), (high u, high v).
    std::vector<uint32_t> quad;
    static constexpr uint32_t kQuadLeaf = 0x80000000u, kQuadEmpty = 0x7fffffffu;
    static uint32_t QuadSplit(uint32_t lo, uint32_t hi) { return hi - lo > 1 ? (lo + hi) / 2 : hi; }

    // The object list of cell (i, j) as [begin, end) into ids; `levels` grows by the quadtree
    // levels descended to find it (none with the array).
    void CellRange(uint32_t i, uint32_t j, uint32_t& begin, uint32_t& end, uint64_t& levels) const {
        if (quad.empty()) {
            const size_t c = size_t(j) * grid.nu + i;
            begin = cellStart[c];
            end = cellStart[c + 1];
            return;
        }
        uint32_t i0 = 0, i1 = grid.nu, j0 = 0, j1 = grid.nv, node = quad[0];
        while (!(node & kQuadLeaf)) {
            const uint32_t im = QuadSplit(i0, i1), jm = QuadSplit(j0, j1);
            const bool hiU = i >= im, hiV = j >= jm;
            (hiU ? i0 : i1) = im;
            (hiV ? j0 : j1) = jm;
            node = quad[node + uint32_t(hiU) + 2 * uint32_t(hiV)];
            ++levels;
        }
        const uint32_t k = node & ~kQuadLeaf;
        if (k == kQuadEmpty) {
            begin = end = 0;
        } else {
            begin = cellStart[k];
            end = cellStart[k + 1];
        }
    }

    size_t Bytes() const {
        return sizeof(Slice) + entries.size() * sizeof(SliceEntry) +
               (cellStart.size() + quad.size()) * sizeof(uint32_t) + 2 * ids.size() * sizeof(uint32_t) +
               marks.size() + (blankStart.size() + blankIds.size() + blankStartDown.size() +
                               blankIdsDown.size()) * sizeof(uint32_t);
    }
};

// Constant-time lookup of the slice at or after a coordinate (5.5.1), kept to a bounded size:
// buckets of equal width over the axis, each naming the first slice at or after its start, and
// Method 1's stepping inside a bucket that holds several slices (bisection where it holds many).
class SliceIndex {
public:
    void Build(const std::vector<float>& positions, float lo, float hi, size_t maxBuckets);
    // The first slice index k with positions[k] >= x (positions.size() if none).
    uint32_t FirstAtOrAbove(const std::vector<float>& positions, float x, uint64_t& steps) const;
    size_t Bytes() const { return first_.size() * sizeof(uint32_t); }
    // Buckets holding more slices than this are bisected rather than stepped through.
    static constexpr uint32_t kSteppedSlices = 8;

private:
    float lo_ = 0, invWidth_ = 1;
    std::vector<uint32_t> first_;
};

// For one axis: columns across all its slices, each listing (ascending) the slices that have a
// face reaching into the column. A ray crossing a slice inside a column can skip to the next
// listed slice while it stays in the column: the slices between hold nothing there.
struct ColumnIndex {
    CellGrid grid;
    std::vector<uint32_t> start;   // grid.NumCells() + 1 offsets
    std::vector<uint32_t> slices;  // slice indices, ascending per column
    size_t Bytes() const { return (start.size() + slices.size()) * sizeof(uint32_t); }
};

// A box between slices (slice indices per axis, lo < hi) that no extent reaches into: a ray
// entering it through a face can jump to where it leaves (5.5.3).
struct BlankBox {
    uint32_t lo[3] = {0, 0, 0};
    uint32_t hi[3] = {0, 0, 0};
    // False once an inserted extent reaches into it; no slice points at it any more, and it
    // keeps its place so the other boxes keep their numbers.
    bool live = true;
};

struct SetStats {
    size_t slices[3] = {0, 0, 0};
    size_t duplicatesRemoved = 0;
    size_t cells = 0;
    size_t emptyCells = 0;
    size_t entries = 0;
    size_t references = 0;  // ids over all cells
    size_t bytes = 0;
    size_t blankBoxes = 0;
    size_t blankMarks = 0;   // cells pointing at blank boxes
    double buildSeconds = 0.0;
};

// The whole structure: all slices of the three axes, in one sequence x then y then z.
class SetStructure {
public:
    // Over every non-degenerate primitive of the scene.
    SetStructure(const Scene& scene, const SetOptions& options);
    // Over the given primitives only; Insert adds the others later. The box and the cell
    // sizes come from the whole scene, so inserting the rest in any order gives the structure
    // that building with all of them gives.
    SetStructure(const Scene& scene, const SetOptions& options,
                 const std::vector<uint32_t>& initialIds);
    // The box, the scale and the extents of every non-degenerate primitive, but no slices
    // yet: what the brick walk needs (a PU of the distributed run's cached scheme, whose
    // bricks come from the AUs). BuildSlices adds them, giving what the first constructor
    // gives; only the slice walk (rays from far outside the scene) needs them.
    struct DeferSlices {
        explicit DeferSlices() = default;
    };
    SetStructure(const Scene& scene, const SetOptions& options, DeferSlices);
    bool SlicesBuilt() const { return slicesBuilt_; }
    void BuildSlices();
    // Before BuildSlices: the slice positions it would make (sorted, duplicates removed, the
    // same floats), and the slice and duplicate counts, without the slices' contents. The
    // request scheme's units cut the extent faces by slice with these alone.
    void PlaceSlicePositions();
    // Before BuildSlices: only the counts PlaceSlicePositions gives (slices per axis,
    // duplicates), on up to three threads, keeping no positions: the statistics of a
    // structure whose walk needs no slices.
    void CountSlicePositions(int threads = 1);

    const Scene& GetScene() const { return scene_; }
    const SetOptions& Options() const { return options_; }
    const Aabb& Box() const { return box_; }

    // Slices of an axis, sorted by position; `Slice(a, k)` is the k-th.
    size_t NumSlices(int axis) const { return positions_[axis].size(); }
    const std::vector<float>& Positions(int axis) const { return positions_[axis]; }
    const Slice& GetSlice(int axis, uint32_t k) const { return slices_[axis][k]; }
    size_t NumSlicesTotal() const { return NumSlices(0) + NumSlices(1) + NumSlices(2); }
    const SliceIndex& Index(int axis) const { return index_[axis]; }
    const std::vector<BlankBox>& BlankBoxes() const { return blank_; }
    // Empty (no cells) when the skip is off.
    const ColumnIndex& Columns(int axis) const { return columns_[axis]; }

    // Adds primitives (ids already in the scene, not yet inserted) to the built structure,
    // rebuilding only the slices they touch (5.9.1). New slice positions are inserted in
    // order. The blank volumes are marked again: new slices renumber the slices they span.
    void Insert(const std::vector<uint32_t>& primIds);

    // An object's extent as the slices see it: its bounds with every face moved outward.
    Aabb ExtentOf(uint32_t primId) const;
    // A box with every face moved outward as the extents' faces are.
    Aabb InflateBox(const Aabb& raw) const;
    // ExtentOf of every inserted primitive, by id (empty boxes for the others).
    const std::vector<Aabb>& Extents() const { return extents_; }
    float Scale() const { return scale_; }

    const SetStats& Stats() const { return stats_; }
    const std::vector<uint32_t>& InsertedIds() const { return insertedIds_; }
    size_t Bytes() const;

    // The relative tolerance of the slice planes: a face is moved outward by this fraction
    // of (|coordinate| + the scene's size), so float hit points never fall outside it.
    static constexpr float kFaceRel = 2e-6f;

    // --cell-store quadtree: the slice's offsets per cell become a quadtree (Slice::quad).
    static void BuildQuadtree(Slice& s);

private:
    // The slices of `ids` from an empty structure (the box and scale kept).
    void BuildSlicesOver(const std::vector<uint32_t>& ids);
    void AddPrimitiveEntries(uint32_t id, std::vector<std::pair<float, SliceEntry>> perAxis[3]);
    // The slices primitive `id` has an entry on along axis a, as f(position, entry marks): its
    // cubical extent's lower face and, where it differs, its upper face (5.4.2); with
    // --marking sphere a sphere's central slice too (6.2, kEntryCentral).
    // (Defined in structure.cpp, its only user.)
    template <typename F>
    void ForEachSlicePosition(uint32_t id, int a, F&& f) const;
    void BuildSliceCells(Slice& slice) const;
    void RebuildIndex();
    void BuildEmptySkips();
    // Mark_Blank_Volumes (5.5.3) over the whole structure, at the first build.
    void MarkBlankVolumes();
    // After an insertion (5.9.1): renumbers the boxes to the new slice indices, drops the
    // boxes the new extents reach into, searches their volumes again, and re-marks only the
    // slices that held or now hold a face of a changed box (or are new).
    void UpdateBlankVolumes(const std::vector<uint32_t>& newIds,
                            const std::vector<float> oldPositions[3],
                            const std::vector<uint8_t> touchedSlices[3]);
    // Step 5 of Mark_Blank_Volumes: the faces of the live boxes into the cells of the slices
    // flagged in only[axis] (all slices when null).
    void MarkBlankFaces(const std::vector<uint8_t>* only);
    void FindBlank(const uint32_t lo[3], const uint32_t hi[3], const std::vector<uint32_t>& ids);
    void UpdateStats();
    float InflateLo(float x) const { return x - kFaceRel * (std::abs(x) + scale_); }
    float InflateHi(float x) const { return x + kFaceRel * (std::abs(x) + scale_); }

    const Scene& scene_;
    SetOptions options_;
    Aabb box_;
    float scale_ = 1.0f;
    float minSpacing_[3] = {0, 0, 0};  // kFixed: the minimum spacing of coordinates per axis
    std::vector<float> positions_[3];
    std::vector<Slice> slices_[3];
    SliceIndex index_[3];
    std::vector<BlankBox> blank_;
    ColumnIndex columns_[3];
    std::vector<uint32_t> insertedIds_;  // ascending
    std::vector<Aabb> extents_;          // by id
    bool slicesBuilt_ = true;
    size_t blankNodesLeft_ = 0;      // during MarkBlankVolumes only
    SetStats stats_;
};

// An estimate of SetStructure's bytes before building it (the memory guard).
size_t EstimateSetBytes(const Scene& scene, const SetOptions& options);

}  // namespace setmpi
