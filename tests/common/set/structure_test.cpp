// The SET structure (src/common/set/structure.cpp): slices at the extents' faces, per-slice
// cell grids and their object lists, the slice index, statistics worked out by hand on a
// three-object scene, the nesting of Lemma 36 (7.12) when the cells are doubled, and
// incremental insertion (5.9.1) against a build of everything at once.
#include "common/set/structure.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "common/set/marks.h"
#include "support/random_scenes.h"

namespace setmpi {
namespace {

using testutil::KindWeights;
using testutil::Layout;
using testutil::RandomSceneOptions;
using testutil::Rng;

int AxisU(int a) { return (a + 1) % 3; }
int AxisV(int a) { return (a + 2) % 3; }

// The slice walk's options: the blank volumes are marked for it only.
SetOptions CountOptions(int u, int v, bool bypass = false) {
    SetOptions o;
    o.walk = SetWalk::kSlices;
    o.sizing = CellSizing::kCount;
    o.cellsU = u;
    o.cellsV = v;
    o.blankBypass = bypass;
    return o;
}

SetOptions SizedOptions(CellSizing sizing, bool bypass = false, int maxCells = 64) {
    SetOptions o;
    o.walk = SetWalk::kSlices;
    o.sizing = sizing;
    o.blankBypass = bypass;
    o.maxCellsPerAxis = maxCells;
    return o;
}

// The ids listed in cell (i, j) of a slice.
std::vector<uint32_t> CellIds(const Slice& s, uint32_t i, uint32_t j) {
    const size_t c = size_t(j) * s.grid.nu + i;
    return std::vector<uint32_t>(s.ids.begin() + s.cellStart[c],
                                 s.ids.begin() + s.cellStart[c + 1]);
}

// ---------------------------------------------------------------------------------------
// The hand-made scene: A, a sphere of radius 1 at (-2, 0, 0) (id 0); B, a sphere of radius 1
// at (2, 0, 0) (id 1); C, the triangle (-1, 0, -1), (1, 0, -1), (0, 0, 1) in the plane y = 0
// (id 2). The scene box is [-3, 3] x [-1, 1] x [-1, 1], centred on the origin, so the local
// frame is the world frame. Raw bounds: A x [-3, -1], B x [1, 3], C x [-1, 1]; A and B y and
// z [-1, 1]; C y [0, 0], z [-1, 1].
//
// Faces are moved outward by kFaceRel * (|x| + scale), scale ~ 6 (the box's largest side):
// a lo face at x goes to x - d(x), a hi face to x + d(x), d(1) = 2e-6 * 7 = 1.4e-5,
// d(3) = 1.8e-5, d(0) = 1.2e-5. So a lo face and a hi face never share a slice (A's hi face
// at x = -1 + 1.4e-5 and C's lo face at x = -1 - 1.4e-5 are two slices), and only faces of
// the same side at the same raw coordinate are duplicates.
using testutil::HandScene;

TEST(SetStructureHandScene, SlicesAndDuplicates) {
    const Scene scene = HandScene();
    ASSERT_EQ(scene.origin, DVec3(0.0));
    const SetStructure set(scene, CountOptions(1, 1));
    const SetStats& st = set.Stats();
    // x: lo faces at -3 (A), 1 (B), -1 (C); hi faces at -1 (A), 3 (B), 1 (C): six distinct
    //    slices, in order A.lo -3-d, C.lo -1-d, A.hi -1+d, B.lo 1-d, C.hi 1+d, B.hi 3+d.
    // y: lo faces -1 (A), -1 (B), 0 (C); hi faces 1 (A), 1 (B), 0 (C): A and B share both
    //    slices, C's two faces are at -d(0) and +d(0): 4 slices, 2 duplicates.
    // z: lo faces -1 three times, hi faces 1 three times: 2 slices, 4 duplicates.
    // 18 faces in all, 12 slices, 6 duplicates removed.
    EXPECT_EQ(st.slices[0], 6u);
    EXPECT_EQ(st.slices[1], 4u);
    EXPECT_EQ(st.slices[2], 2u);
    EXPECT_EQ(st.duplicatesRemoved, 6u);
    EXPECT_EQ(st.entries, 18u);
    const std::vector<float>& x = set.Positions(0);
    ASSERT_EQ(x.size(), 6u);
    EXPECT_LT(x[0], -3.0f);
    EXPECT_LT(x[1], -1.0f);
    EXPECT_GT(x[2], -1.0f);
    EXPECT_LT(x[3], 1.0f);
    EXPECT_GT(x[4], 1.0f);
    EXPECT_GT(x[5], 3.0f);
    EXPECT_NEAR(x[2] - x[1], 2.8e-5, 1e-6);  // A.hi and C.lo: 2 d(1) apart
    const uint32_t expectedX[6] = {0, 2, 0, 1, 2, 1};
    for (uint32_t k = 0; k < 6; ++k) {
        const Slice& s = set.GetSlice(0, k);
        ASSERT_EQ(s.entries.size(), 1u) << k;
        EXPECT_EQ(s.entries[0].primId, expectedX[k]) << k;
    }
    EXPECT_EQ(set.GetSlice(1, 0).entries.size(), 2u);  // A and B at y = -1 - d
    EXPECT_EQ(set.GetSlice(2, 1).entries.size(), 3u);  // A, B and C at z = 1 + d
}

// kCount: every slice has N x M cells over the box's (u, v) rectangle, u = (axis + 1) % 3,
// v = (axis + 2) % 3. A face is marked in every cell its rectangle overlaps.
TEST(SetStructureHandScene, CountSizingCellsAndEmptyCells) {
    const Scene scene = HandScene();
    {
        // 1 x 1: 12 slices x 1 cell, each slice has a face, so no empty cell; every face is
        // one reference: 18.
        const SetStats& st = SetStructure(scene, CountOptions(1, 1)).Stats();
        EXPECT_EQ(st.cells, 12u);
        EXPECT_EQ(st.emptyCells, 0u);
        EXPECT_EQ(st.references, 18u);
    }
    {
        // 4 x 2 (cellsU = 4, cellsV = 2): 12 x 8 = 96 cells.
        // x slices (u = y in 4 cells of 0.5 with boundaries -0.5, 0, 0.5; v = z in 2 cells,
        //   boundary 0): A's and B's faces cover the whole y-z square: 8 cells each. C's faces
        //   have y in [-1.2e-5, 1.2e-5], across the boundary y = 0: cells u = 1, 2, both v:
        //   4 cells, 4 empty. x: 4 slices x 8 + 2 x 4 = 40 references, 2 x 4 = 8 empty cells.
        // y slices (u = z in 4 cells; v = x in 2 cells, boundary x = 0): on y = -1 and y = 1,
        //   A (x < 0) fills v = 0 and B fills v = 1: 8 of 8 cells, 8 references each. C's
        //   faces, x in [-1, 1], span both v: 8 cells, 8 references each. y: 32 references,
        //   no empty cell.
        // z slices (u = x in 4 cells of 1.5, boundaries -1.5, 0, 1.5; v = y in 2 cells,
        //   boundary 0): A (x in [-3, -1]) u = 0, 1; B u = 2, 3; C (x in [-1, 1]) u = 1, 2 and
        //   (y across 0) v = 0, 1: 4 + 4 + 4 = 12 references per slice, all 8 cells marked.
        //   z: 24 references, no empty cell.
        // Total: 96 cells, 8 empty, 40 + 32 + 24 = 96 references.
        const SetStructure set(scene, CountOptions(4, 2));
        const SetStats& st = set.Stats();
        EXPECT_EQ(st.cells, 96u);
        EXPECT_EQ(st.emptyCells, 8u);
        EXPECT_EQ(st.references, 96u);
        // C's low x slice: only cells u = 1, 2 of each row.
        const Slice& cLo = set.GetSlice(0, 1);
        for (uint32_t j = 0; j < 2; ++j) {
            for (uint32_t i = 0; i < 4; ++i) {
                EXPECT_EQ(CellIds(cLo, i, j).size(), (i == 1 || i == 2) ? 1u : 0u) << i << j;
            }
        }
        // z = -1 - d, cell (u = 1, v = 0): A and C.
        EXPECT_EQ(CellIds(set.GetSlice(2, 0), 1, 0), (std::vector<uint32_t>{0, 2}));
    }
    {
        // 8 x 8: 12 x 64 = 768 cells.
        // x slices (u = y, cells of 0.25; v = z, cells of 0.25): A, B: 64 cells each slice;
        //   C: u = 3, 4 (across y = 0) x 8 = 16 cells, 48 empty. References 4 x 64 + 2 x 16 =
        //   288; empty 96.
        // y slices (u = z, 8 cells of 0.25; v = x, 8 cells of 0.75, boundaries -2.25, -1.5,
        //   -0.75, 0, ...): A's x in [-3, -1] gives v = 0..2 (-1 lies in [-1.5, -0.75]), B's
        //   v = 5..7: 24 cells each, on y = +-1 48 marked, 16 empty (v = 3, 4). C's x in
        //   [-1, 1] gives v = 2..5: 32 cells, 32 empty. References 2 x 48 + 2 x 32 = 160;
        //   empty 2 x 16 + 2 x 32 = 96.
        // z slices (u = x, 8 cells of 0.75; v = y, 8 cells of 0.25): A u = 0..2 x 8 = 24, B
        //   u = 5..7 x 8 = 24, C u = 2..5 x v = 3, 4 = 8 cells, of which u = 3, 4 (4 cells)
        //   are new: 52 marked, 12 empty per slice. References 2 x 56 = 112; empty 24.
        // Total: 768 cells, 96 + 96 + 24 = 216 empty, 288 + 160 + 112 = 560 references.
        const SetStats& st = SetStructure(scene, CountOptions(8, 8)).Stats();
        EXPECT_EQ(st.cells, 768u);
        EXPECT_EQ(st.emptyCells, 216u);
        EXPECT_EQ(st.references, 560u);
    }
    {
        // The blank bypass adds blank grids, never object cells.
        const SetStats& st = SetStructure(scene, CountOptions(4, 2, true)).Stats();
        EXPECT_EQ(st.cells, 96u);
        EXPECT_EQ(st.emptyCells, 8u);
        EXPECT_EQ(st.references, 96u);
        EXPECT_EQ(SetStructure(scene, CountOptions(4, 2, false)).Stats().blankBoxes, 0u);
    }
}

// kFixed (5.6.1.2): one cell size per axis, the minimum non-zero spacing of the raw extent
// coordinates, over the structure's box; kVarying (5.6.1.3): per slice, from the faces on it.
TEST(SetStructureHandScene, FixedAndVaryingSizing) {
    const Scene scene = HandScene();
    {
        // Raw bound coordinates: x -3, -1 (A), 1, 3 (B), -1, 1 (C): smallest gap 2. y -1, 1,
        // -1, 1, 0, 0: gap 1. z -1, 1 three times: gap 2. The box is [-3, 3] x [-1, 1] x
        // [-1, 1] grown by ~2.7e-5 per side (primBounds, scene bounds, then kFaceRel), so
        // its sides are 6 + 5e-5 and 2 + 5e-5, and ceil(side / gap) takes one cell more than
        // the gap would make exact: x 4 (ceil(3.00003)), y 3 (ceil(2.00005)), z 2
        // (ceil(1.00003)).
        // x slices (u = y 3 cells, v = z 2 cells): 6 cells, 6 slices = 36. C's faces (y
        //   across 0) lie in u = 1 only: 2 marked, 4 empty, twice: 8 empty.
        // y slices (u = z 2 cells, v = x 4 cells of 1.5): 8 cells, 4 slices = 32. y = +-1:
        //   A v = 0, 1 and B v = 2, 3: full. C (x in [-1, 1]) v = 1, 2: 4 marked, 4 empty,
        //   twice: 8 empty.
        // z slices (u = x 4 cells, v = y 3 cells): 12 cells, 2 slices = 24. A fills u = 0, 1,
        //   B u = 2, 3: full.
        // Total 36 + 32 + 24 = 92 cells, 16 empty.
        const SetStats& st = SetStructure(scene, SizedOptions(CellSizing::kFixed)).Stats();
        EXPECT_EQ(st.cells, 92u);
        EXPECT_EQ(st.emptyCells, 16u);
    }
    {
        // kVarying: a slice's grid covers the union of its faces, with cells of the smallest
        // gap between the faces' (inflated) u and v bounds that is larger than twice the faces'
        // outward move (ignore = 4 * 2e-6 * (scale + max |u| + max |v|)): smaller gaps are one
        // coordinate seen through an upper and a lower face. At most 64 cells per axis.
        // x slices: one face each, gap = its side: 1 x 1 cell, 6 cells.
        // y = -1 - d and 1 + d: A and B. u = z: both [-1 - d, 1 + d]: 1 cell. v = x: bounds
        //   -3 - d(3), -1 + d(1), 1 - d(1), 3 + d(3); gaps 2 + 3.2e-5, 2 - 2.8e-5, ...: the
        //   smallest is 2 - 2.8e-5, and ceil((6 + 3.6e-5) / (2 - 2.8e-5)) = ceil(3.00006) =
        //   4 cells of 1.5: A v = 0, 1, B v = 2, 3, full. 4 cells each.
        // y = -+d(0): C alone: 1 cell each. y: 4 + 4 + 1 + 1 = 10 cells.
        // z = -1 - d and 1 + d: A, B, C; ignore = 8e-6 * (6 + 3 + 1) = 8e-5. u = x bounds
        //   -3 - d(3), -1 - d(1) (C), -1 + d(1) (A), 1 - d(1) (B), 1 + d(1) (C), 3 + d(3):
        //   the gaps of 2 d(1) = 2.8e-5 (A's and C's raw bounds coincide at x = -1) are
        //   ignored, the smallest left is 2 - 2.8e-5: 4 cells of 1.5. v = y bounds -1 - d,
        //   -d(0), +d(0), 1 + d: 2 d(0) = 2.4e-5 ignored, the smallest left 1 - 2.6e-5:
        //   ceil((2 + 2.8e-5) / (1 - 2.6e-5)) = 3 cells. 4 x 3 = 12 cells per slice, 24.
        //   A fills u = 0, 1 and B u = 2, 3 over all v: full.
        // Total 6 + 10 + 24 = 40 cells, none empty. (Without the ignore rule the 2.8e-5 gaps
        // drove the z slices to the 64 x 64 bound: 8208 cells, 2480 empty.)
        const SetStats& st = SetStructure(scene, SizedOptions(CellSizing::kVarying)).Stats();
        EXPECT_EQ(st.cells, 40u);
        EXPECT_EQ(st.emptyCells, 0u);
    }
}

// ---------------------------------------------------------------------------------------
// Invariants on random scenes, checked against an independent recount from ExtentOf.

std::vector<uint32_t> LiveIds(const Scene& scene) {
    std::vector<uint32_t> ids;
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        if (!(scene.prims[id].flags & kDegenerate)) ids.push_back(id);
    }
    return ids;
}

void ExpectConsistent(const Scene& scene, const SetStructure& set, const std::string& what) {
    SCOPED_TRACE(what);
    const SetOptions& o = set.Options();
    // The objects in the structure: every non-degenerate one, or those inserted so far.
    const std::vector<uint32_t>& live = set.InsertedIds();
    for (uint32_t id : live) ASSERT_FALSE(scene.prims[id].flags & kDegenerate) << id;
    size_t faces = 0, slices = 0, cells = 0, empty = 0, entries = 0, refs = 0;
    for (uint32_t id : live) {
        const Aabb x = set.ExtentOf(id);
        // A float hit point lies in the primitive's box; the extent must hold that box.
        const Aabb& b = scene.primBounds[id];
        ASSERT_TRUE(x.lo.x <= b.lo.x && x.lo.y <= b.lo.y && x.lo.z <= b.lo.z &&
                    x.hi.x >= b.hi.x && x.hi.y >= b.hi.y && x.hi.z >= b.hi.z)
            << "extent of " << id << " does not hold its box";
        // The structure's box holds every extent.
        ASSERT_TRUE(set.Box().Contains(x.lo) && set.Box().Contains(x.hi)) << id;
    }
    for (int a = 0; a < 3; ++a) {
        const int u = AxisU(a), v = AxisV(a);
        // The slice positions are exactly the distinct face coordinates.
        std::vector<float> coords;
        for (uint32_t id : live) {
            const Aabb x = set.ExtentOf(id);
            coords.push_back(x.lo[a]);
            if (x.hi[a] != x.lo[a]) coords.push_back(x.hi[a]);
        }
        faces += coords.size();
        std::sort(coords.begin(), coords.end());
        coords.erase(std::unique(coords.begin(), coords.end()), coords.end());
        ASSERT_EQ(set.Positions(a), coords) << "axis " << a;
        ASSERT_EQ(set.NumSlices(a), coords.size());
        slices += coords.size();

        for (uint32_t k = 0; k < set.NumSlices(a); ++k) {
            const Slice& s = set.GetSlice(a, k);
            ASSERT_EQ(s.axis, a);
            ASSERT_EQ(s.position, coords[k]);
            // Its entries: exactly the objects with a face on it, with that face's rectangle.
            std::vector<uint32_t> expectIds, gotIds;
            for (uint32_t id : live) {
                const Aabb x = set.ExtentOf(id);
                if (x.lo[a] == s.position || x.hi[a] == s.position) expectIds.push_back(id);
            }
            for (const SliceEntry& e : s.entries) {
                gotIds.push_back(e.primId);
                const Aabb x = set.ExtentOf(e.primId);
                ASSERT_TRUE(e.u0 == x.lo[u] && e.u1 == x.hi[u] && e.v0 == x.lo[v] &&
                            e.v1 == x.hi[v])
                    << "face of " << e.primId << " on axis " << a << " slice " << k;
            }
            std::sort(gotIds.begin(), gotIds.end());
            ASSERT_EQ(gotIds, expectIds) << "axis " << a << " slice " << k;
            ASSERT_FALSE(s.entries.empty());
            entries += s.entries.size();

            const CellGrid& g = s.grid;
            ASSERT_GE(g.nu, 1u);
            ASSERT_GE(g.nv, 1u);
            if (o.sizing == CellSizing::kCount) {
                ASSERT_EQ(g.nu, uint32_t(o.cellsU));
                ASSERT_EQ(g.nv, uint32_t(o.cellsV));
                ASSERT_EQ(g.u0, set.Box().lo[u]);
                ASSERT_EQ(g.v0, set.Box().lo[v]);
            } else {
                ASSERT_LE(g.nu, uint32_t(o.maxCellsPerAxis));
                ASSERT_LE(g.nv, uint32_t(o.maxCellsPerAxis));
            }
            ASSERT_EQ(s.cellStart.size(), g.NumCells() + 1);
            ASSERT_EQ(s.cellStart.back(), s.ids.size());
            cells += g.NumCells();
            refs += s.ids.size();
            // Each cell lists, ascending, the faces whose rectangle overlaps it (the same
            // clamped index arithmetic as lookups), and a face lists in every cell its
            // rectangle overlaps geometrically (in double, away from the cell's edges).
            for (uint32_t j = 0; j < g.nv; ++j) {
                for (uint32_t i = 0; i < g.nu; ++i) {
                    const std::vector<uint32_t> ids = CellIds(s, i, j);
                    empty += ids.empty();
                    ASSERT_TRUE(std::is_sorted(ids.begin(), ids.end()));
                    std::vector<uint32_t> expect;
                    const double cu0 = double(g.u0) + double(i) * g.du, cu1 = cu0 + g.du;
                    const double cv0 = double(g.v0) + double(j) * g.dv, cv1 = cv0 + g.dv;
                    const double mu = 1e-4 * g.du, mv = 1e-4 * g.dv;
                    for (const SliceEntry& e : s.entries) {
                        uint32_t i0, i1, j0, j1;
                        g.RangeU(e.u0, e.u1, i0, i1);
                        g.RangeV(e.v0, e.v1, j0, j1);
                        const bool listed = i >= i0 && i <= i1 && j >= j0 && j <= j1;
                        if (listed) expect.push_back(e.primId);
                        const bool overlaps = e.u1 > cu0 + mu && e.u0 < cu1 - mu &&
                                              e.v1 > cv0 + mv && e.v0 < cv1 - mv;
                        ASSERT_TRUE(listed || !overlaps)
                            << "face of " << e.primId << " overlaps cell " << i << "," << j
                            << " of axis " << a << " slice " << k << " but is not listed";
                    }
                    std::sort(expect.begin(), expect.end());
                    ASSERT_EQ(ids, expect) << "axis " << a << " slice " << k << " cell " << i
                                           << "," << j;
                }
            }
        }
        // The slice index finds the first slice at or after any coordinate.
        Rng rng(17 + a);
        const std::vector<float>& pos = set.Positions(a);
        std::vector<float> probes = {-kInf, kInf, set.Box().lo[a], set.Box().hi[a],
                                     -1e30f, 1e30f};
        for (float p : pos) {
            probes.push_back(p);
            probes.push_back(std::nextafter(p, -kInf));
            probes.push_back(std::nextafter(p, kInf));
        }
        for (int q = 0; q < 200; ++q) {
            const float lo = set.Box().lo[a], hi = set.Box().hi[a];
            const float w = hi - lo;
            probes.push_back(float(rng.Uniform(lo - w, hi + w)));
        }
        for (float p : probes) {
            uint64_t steps = 0;
            const uint32_t k = set.Index(a).FirstAtOrAbove(pos, p, steps);
            const uint32_t expect =
                uint32_t(std::lower_bound(pos.begin(), pos.end(), p) - pos.begin());
            ASSERT_EQ(k, expect) << "axis " << a << " x " << p;
        }
    }
    const SetStats& st = set.Stats();
    EXPECT_EQ(st.slices[0] + st.slices[1] + st.slices[2], slices);
    EXPECT_EQ(st.duplicatesRemoved, faces - slices);
    EXPECT_EQ(st.entries, entries);
    EXPECT_EQ(st.cells, cells);
    EXPECT_EQ(st.emptyCells, empty);
    EXPECT_EQ(st.references, refs);
    EXPECT_EQ(st.bytes, set.Bytes());
    EXPECT_GT(set.Bytes(), 0u);
    if (!o.blankBypass) {
        EXPECT_EQ(st.blankBoxes, 0u);
        EXPECT_EQ(st.blankMarks, 0u);
    }
    // Slices point only at live blank boxes.
    for (int a = 0; a < 3; ++a) {
        for (uint32_t k = 0; k < set.NumSlices(a); ++k) {
            const Slice& sl = set.GetSlice(a, k);
            for (const std::vector<uint32_t>* ids : {&sl.blankIds, &sl.blankIdsDown}) {
                for (uint32_t bi : *ids) {
                    ASSERT_LT(bi, set.BlankBoxes().size());
                    ASSERT_TRUE(set.BlankBoxes()[bi].live) << "slice points at a dead box";
                }
            }
        }
    }
    // Live blank boxes lie between slices, and no extent reaches into their interior.
    for (const BlankBox& b : set.BlankBoxes()) {
        if (!b.live) continue;
        Aabb cube;
        for (int a = 0; a < 3; ++a) {
            ASSERT_LT(b.lo[a], b.hi[a]);
            ASSERT_LT(b.hi[a], set.NumSlices(a));
            cube.lo[a] = set.Positions(a)[b.lo[a]];
            cube.hi[a] = set.Positions(a)[b.hi[a]];
        }
        for (uint32_t id : live) {
            const Aabb x = set.ExtentOf(id);
            const bool reaches = x.lo.x < cube.hi.x && x.hi.x > cube.lo.x &&
                                 x.lo.y < cube.hi.y && x.hi.y > cube.lo.y &&
                                 x.lo.z < cube.hi.z && x.hi.z > cube.lo.z;
            ASSERT_FALSE(reaches) << "extent of " << id << " reaches into a blank box";
        }
    }
}

// Slices bunched into one bucket (balls has slices 1e-8 apart): the lookup still finds the
// first slice at or after any coordinate, and bisects the bucket instead of stepping through
// it, so its steps stay logarithmic.
TEST(SliceIndexCrowded, BisectsABucketOfManySlices) {
    std::vector<float> pos;
    for (int i = 0; i < 4096; ++i) pos.push_back(0.5f + float(i) * 1e-7f);
    pos.push_back(0.25f);
    pos.push_back(0.75f);
    std::sort(pos.begin(), pos.end());
    SliceIndex index;
    index.Build(pos, 0.0f, 1.0f, 16);  // 16 buckets: one holds 4096 slices
    Rng rng(5);
    for (int q = 0; q < 2000; ++q) {
        const float x = q % 2 ? pos[size_t(rng.Uniform(0.0, double(pos.size() - 1)))]
                              : float(rng.Uniform(0.49999, 0.50045));
        for (float p : {x, std::nextafter(x, -kInf), std::nextafter(x, kInf)}) {
            uint64_t steps = 0;
            const uint32_t k = index.FirstAtOrAbove(pos, p, steps);
            ASSERT_EQ(k, uint32_t(std::lower_bound(pos.begin(), pos.end(), p) - pos.begin()))
                << "x " << p;
            ASSERT_LE(steps, 16u) << "x " << p;  // log2(4096) = 12 halvings, and the check
        }
    }
}

// A random scene of the invariant tests: some degenerate, duplicated and axis-aligned objects.
Scene InvariantScene(size_t n, uint64_t seed, const KindWeights& kinds, Layout layout,
                     double duplicateFraction) {
    RandomSceneOptions so;
    so.nPrims = n;
    so.seed = seed;
    so.kinds = kinds;
    so.layout = layout;
    so.degenerateFraction = 0.1;
    so.duplicateFraction = duplicateFraction;
    so.axisAlignedFraction = 0.3;
    return testutil::RandomScene(so);
}

TEST(SetStructureInvariants, RandomScenes) {
    const std::vector<SetOptions> configs = {
        CountOptions(1, 1), CountOptions(3, 5), CountOptions(8, 8, true),
        CountOptions(32, 32), SizedOptions(CellSizing::kFixed, false, 16),
        SizedOptions(CellSizing::kVarying, true), SizedOptions(CellSizing::kVarying, false, 5)};
    uint64_t seed = 500;
    for (const KindWeights& kinds :
         {KindWeights{}, KindWeights::Only(PrimKind::kSphere), KindWeights{0, 1, 0, 1, 0},
          KindWeights::Only(PrimKind::kCone)}) {
        for (Layout layout : {Layout::kSpread, Layout::kClustered}) {
            for (size_t n : {1, 5, 40, 150}) {
                const Scene scene = InvariantScene(n, ++seed, kinds, layout, 0.1);
                if (LiveIds(scene).empty()) continue;
                for (size_t c = 0; c < configs.size(); ++c) {
                    const std::string what =
                        "seed " + std::to_string(seed) + " config " + std::to_string(c);
                    const SetStructure set(scene, configs[c]);
                    ASSERT_EQ(set.InsertedIds(), LiveIds(scene));
                    ExpectConsistent(scene, set, what);
                    // Over every third id only (Insert's starting point).
                    std::vector<uint32_t> some;
                    for (uint32_t id = 0; id < scene.NumPrims(); id += 3) some.push_back(id);
                    ExpectConsistent(scene, SetStructure(scene, configs[c], some),
                                     what + " every third id");
                    if (HasFatalFailure()) return;
                }
            }
        }
    }
}

// PlaceSlicePositions (the request scheme's set-up) places the slices a full build makes,
// float for float, with the same counts, and BuildSlices afterwards is the full build.
TEST(SetStructurePositionsOnly, EqualTheFullBuildsPositions) {
    uint64_t seed = 900;
    for (const KindWeights& kinds : {KindWeights{}, KindWeights::Only(PrimKind::kSphere)}) {
        for (Layout layout : {Layout::kSpread, Layout::kClustered}) {
            for (size_t n : {1, 40, 300}) {
                // More shared coordinates: duplicates to remove.
                const Scene scene = InvariantScene(n, ++seed, kinds, layout, 0.2);
                for (uint8_t marking : {uint8_t(0), uint8_t(kMarkSphere)}) {
                    SetOptions o;
                    o.marking = marking;  // sphere: the central slices too
                    const SetStructure full(scene, o);
                    SetStructure placed(scene, o, SetStructure::DeferSlices{});
                    placed.PlaceSlicePositions();
                    const std::string what = "seed " + std::to_string(seed) + " marking " +
                                             std::to_string(marking);
                    for (int a = 0; a < 3; ++a) {
                        ASSERT_EQ(placed.Positions(a), full.Positions(a)) << what << " axis " << a;
                        EXPECT_EQ(placed.Stats().slices[a], full.Stats().slices[a]) << what;
                    }
                    EXPECT_EQ(placed.Stats().duplicatesRemoved, full.Stats().duplicatesRemoved)
                        << what;
                    placed.BuildSlices();
                    for (int a = 0; a < 3; ++a) {
                        ASSERT_EQ(placed.Positions(a), full.Positions(a)) << what << " rebuilt";
                    }
                    EXPECT_EQ(placed.Stats().duplicatesRemoved, full.Stats().duplicatesRemoved)
                        << what << " rebuilt";
                    // (ExpectConsistent knows the cubical slices only.)
                    if (marking == 0) ExpectConsistent(scene, placed, what + " rebuilt");
                }
            }
        }
    }
}

TEST(SetStructureCountsOnly, EqualTheFullBuildsCounts) {
    uint64_t seed = 950;
    for (const KindWeights& kinds : {KindWeights{}, KindWeights::Only(PrimKind::kSphere)}) {
        for (size_t n : {1, 40, 300}) {
            const Scene scene = InvariantScene(n, ++seed, kinds, Layout::kClustered, 0.3);
            for (uint8_t marking : {uint8_t(0), uint8_t(kMarkSphere)}) {
                for (int threads : {1, 2, 3}) {
                    SetOptions o;
                    o.marking = marking;
                    const SetStructure full(scene, o);
                    SetStructure counted(scene, o, SetStructure::DeferSlices{});
                    counted.CountSlicePositions(threads);
                    const std::string what = "seed " + std::to_string(seed) + " marking " +
                                             std::to_string(marking) + " threads " +
                                             std::to_string(threads);
                    for (int a = 0; a < 3; ++a) {
                        EXPECT_EQ(counted.Stats().slices[a], full.Stats().slices[a]) << what;
                        EXPECT_TRUE(counted.Positions(a).empty()) << what;  // none kept
                    }
                    EXPECT_EQ(counted.Stats().duplicatesRemoved, full.Stats().duplicatesRemoved)
                        << what;
                }
            }
        }
    }
}

TEST(SetStructureInvariants, FarAndSmallScenes) {
    // Through BuildScene's rebasing: at 1e5, and scaled by 1e-3.
    for (const auto& [centre, extent] : {std::pair{DVec3(1e5, -1e5, 5e4), 10.0},
                                        std::pair{DVec3(0.0), 1e-2},
                                        std::pair{DVec3(-1e5, 3e4, 1e5), 1e-2}}) {
        RandomSceneOptions so;
        so.nPrims = 120;
        so.seed = 77;
        so.center = centre;
        so.extent = extent;
        const Scene scene = testutil::RandomScene(so);
        ExpectConsistent(scene, SetStructure(scene, CountOptions(8, 8, true)), "count 8x8");
        ExpectConsistent(scene, SetStructure(scene, SizedOptions(CellSizing::kVarying)),
                         "varying");
    }
}

TEST(SetStructureInvariants, EmptyAndDegenerateScenes) {
    const Scene empty = BuildScene(SceneDesc{}, BuildOptions{});
    const SetStructure s0(empty, SetOptions{});
    EXPECT_EQ(s0.NumSlicesTotal(), 0u);
    EXPECT_EQ(s0.Stats().cells, 0u);
    EXPECT_EQ(s0.Stats().duplicatesRemoved, 0u);

    RandomSceneOptions so;
    so.nPrims = 30;
    so.degenerateFraction = 1.0;
    const Scene degenerate = testutil::RandomScene(so);
    ASSERT_EQ(degenerate.nDegenerate, degenerate.NumPrims());
    const SetStructure s1(degenerate, SetOptions{});
    EXPECT_EQ(s1.NumSlicesTotal(), 0u);
    EXPECT_EQ(s1.Stats().entries, 0u);
}

// ---------------------------------------------------------------------------------------
// Lemma 36 (7.12): doubling the cells of a slice replaces each cell by four; an unmarked cell
// gives four unmarked cells, a marked one four cells whose lists are subsets of its list
// (and whose union is its list). So no cell of the finer grid lists more than its parent.
TEST(SetStructureLemma36, DoubledCellsNestInTheirParents) {
    uint64_t seed = 900;
    for (Layout layout : {Layout::kSpread, Layout::kClustered}) {
        for (const KindWeights& kinds : {KindWeights{}, KindWeights{0, 1, 0, 1, 0}}) {
            RandomSceneOptions so;
            so.nPrims = 250;
            so.seed = ++seed;
            so.layout = layout;
            so.kinds = kinds;
            so.axisAlignedFraction = 0.3;
            const Scene scene = testutil::RandomScene(so);
            for (const auto& [nu, nv] : std::initializer_list<std::pair<int, int>>{
                     {1, 1}, {2, 2}, {3, 5}, {4, 4}, {8, 8}, {7, 2}, {16, 16}}) {
                SCOPED_TRACE(std::to_string(nu) + "x" + std::to_string(nv) + " seed " +
                             std::to_string(seed));
                const SetStructure coarse(scene, CountOptions(nu, nv));
                const SetStructure fine(scene, CountOptions(2 * nu, 2 * nv));
                size_t coarseRefs = 0, fineMax = 0, coarseMax = 0;
                for (int a = 0; a < 3; ++a) {
                    ASSERT_EQ(coarse.Positions(a), fine.Positions(a));
                    for (uint32_t k = 0; k < coarse.NumSlices(a); ++k) {
                        const Slice& c = coarse.GetSlice(a, k);
                        const Slice& f = fine.GetSlice(a, k);
                        coarseRefs += c.ids.size();
                        for (uint32_t j = 0; j < c.grid.nv; ++j) {
                            for (uint32_t i = 0; i < c.grid.nu; ++i) {
                                const std::vector<uint32_t> parent = CellIds(c, i, j);
                                coarseMax = std::max(coarseMax, parent.size());
                                std::vector<uint32_t> all;
                                for (uint32_t q = 0; q < 4; ++q) {
                                    const std::vector<uint32_t> child =
                                        CellIds(f, 2 * i + (q & 1), 2 * j + (q >> 1));
                                    fineMax = std::max(fineMax, child.size());
                                    ASSERT_TRUE(std::includes(parent.begin(), parent.end(),
                                                              child.begin(), child.end()))
                                        << "axis " << a << " slice " << k << " cell " << i
                                        << "," << j << " child " << q;
                                    all.insert(all.end(), child.begin(), child.end());
                                }
                                std::sort(all.begin(), all.end());
                                all.erase(std::unique(all.begin(), all.end()), all.end());
                                ASSERT_EQ(all, parent) << "axis " << a << " slice " << k
                                                       << " cell " << i << "," << j;
                            }
                        }
                    }
                }
                EXPECT_LE(fineMax, coarseMax);
                EXPECT_GE(fine.Stats().references, coarseRefs);  // more cells, more pointers
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Incremental insertion (5.9.1): built over a first batch, then Insert for the others, the
// structure must be the one built from everything at once, slice by slice and cell by cell.
// The blank volumes are the exception: Insert searches again only the boxes the new extents
// reach into, so its boxes may differ from one search over everything; they must be valid
// (ExpectConsistent) and the walk's answers the same (the tracer's insertion tests).

void ExpectSameStructure(const SetStructure& a, const SetStructure& b) {
    const SetStats &sa = a.Stats(), &sb = b.Stats();
    for (int x = 0; x < 3; ++x) EXPECT_EQ(sa.slices[x], sb.slices[x]) << "axis " << x;
    EXPECT_EQ(sa.duplicatesRemoved, sb.duplicatesRemoved);
    EXPECT_EQ(sa.cells, sb.cells);
    EXPECT_EQ(sa.emptyCells, sb.emptyCells);
    EXPECT_EQ(sa.entries, sb.entries);
    EXPECT_EQ(sa.references, sb.references);
    for (int x = 0; x < 3; ++x) {
        ASSERT_EQ(a.Positions(x), b.Positions(x)) << "axis " << x;
        for (uint32_t k = 0; k < a.NumSlices(x); ++k) {
            const Slice &p = a.GetSlice(x, k), &q = b.GetSlice(x, k);
            ASSERT_EQ(p.entries.size(), q.entries.size()) << "axis " << x << " slice " << k;
            for (size_t e = 0; e < p.entries.size(); ++e) {
                ASSERT_EQ(p.entries[e].primId, q.entries[e].primId);
            }
            ASSERT_TRUE(p.grid.u0 == q.grid.u0 && p.grid.v0 == q.grid.v0 &&
                        p.grid.du == q.grid.du && p.grid.dv == q.grid.dv &&
                        p.grid.nu == q.grid.nu && p.grid.nv == q.grid.nv)
                << "grid of axis " << x << " slice " << k << ": " << p.grid.nu << "x"
                << p.grid.nv << " vs " << q.grid.nu << "x" << q.grid.nv;
            ASSERT_EQ(p.cellStart, q.cellStart) << "axis " << x << " slice " << k;
            ASSERT_EQ(p.ids, q.ids) << "axis " << x << " slice " << k;
        }
        ASSERT_EQ(a.Columns(x).start, b.Columns(x).start) << "axis " << x;
        ASSERT_EQ(a.Columns(x).slices, b.Columns(x).slices) << "axis " << x;
    }
}

// Builds over the first batch, then inserts the others one after the other.
void ExpectInsertEqualsBuild(const Scene& scene, const SetOptions& options,
                             const std::vector<std::vector<uint32_t>>& batches) {
    SetStructure incremental(scene, options, batches[0]);
    for (size_t b = 1; b < batches.size(); ++b) incremental.Insert(batches[b]);
    const SetStructure built(scene, options);
    ExpectSameStructure(incremental, built);
    ExpectConsistent(scene, incremental, "after the insertions");
    EXPECT_EQ(incremental.InsertedIds(), LiveIds(scene));
}

// Insertion re-searches only the blank boxes a new extent reaches into: every other box
// survives, renumbered to the same coordinates.
TEST(SetStructureInsert, KeepsTheBlankBoxesItDoesNotReach) {
    RandomSceneOptions so;
    so.nPrims = 300;
    so.seed = 42;
    so.maxSize = 0.05;
    const Scene scene = testutil::RandomScene(so);
    std::vector<uint32_t> allButOne = LiveIds(scene);
    const uint32_t last = allButOne.back();
    allButOne.pop_back();
    SetStructure set(scene, CountOptions(4, 4, true), allButOne);
    struct Coords { float lo[3], hi[3]; };
    auto live = [](const SetStructure& s) {
        std::vector<Coords> out;
        for (const BlankBox& b : s.BlankBoxes()) {
            if (!b.live) continue;
            Coords c;
            for (int a = 0; a < 3; ++a) {
                c.lo[a] = s.Positions(a)[b.lo[a]];
                c.hi[a] = s.Positions(a)[b.hi[a]];
            }
            out.push_back(c);
        }
        return out;
    };
    const std::vector<Coords> before = live(set);
    ASSERT_GT(before.size(), 20u);
    set.Insert({last});
    const std::vector<Coords> after = live(set);
    const Aabb x = set.ExtentOf(last);
    size_t kept = 0, reached = 0;
    for (const Coords& c : before) {
        const bool reaches = x.lo.x < c.hi[0] && x.hi.x > c.lo[0] && x.lo.y < c.hi[1] &&
                             x.hi.y > c.lo[1] && x.lo.z < c.hi[2] && x.hi.z > c.lo[2];
        const bool found = std::any_of(after.begin(), after.end(), [&](const Coords& d) {
            return std::equal(c.lo, c.lo + 3, d.lo) && std::equal(c.hi, c.hi + 3, d.hi);
        });
        if (reaches) {
            ++reached;
            EXPECT_FALSE(found) << "a box the new extent reaches into survived";
        } else {
            ++kept;
            EXPECT_TRUE(found) << "a box the new extent does not reach was dropped";
        }
    }
    EXPECT_GT(kept, 0u);
    EXPECT_GT(reached, 0u);
    ExpectConsistent(scene, set, "after inserting one");
}

// All ids (degenerate ones too, which Insert must leave out) in a random order, so batches
// interleave in space and in id, cut in n; a few ids are repeated in a later batch.
std::vector<std::vector<uint32_t>> RandomBatches(const Scene& scene, int n, uint64_t seed) {
    std::vector<uint32_t> live(scene.NumPrims());
    for (uint32_t id = 0; id < live.size(); ++id) live[id] = id;
    Rng rng(seed);
    for (size_t i = live.size(); i > 1; --i) std::swap(live[i - 1], live[rng.Below(i)]);
    std::vector<std::vector<uint32_t>> batches(n);
    for (size_t i = 0; i < live.size(); ++i) batches[i * n / live.size()].push_back(live[i]);
    for (int b = 1; b < n; ++b) {
        for (size_t k = 0; k < 3 && k < batches[b - 1].size(); ++k) {
            batches[b].push_back(batches[b - 1][k]);  // already inserted
        }
        batches[b].push_back(batches[b].front());  // twice in one batch
    }
    return batches;
}

TEST(SetStructureInsert, BatchesEqualOneBuild) {
    const std::vector<std::pair<std::string, SetOptions>> configs = {
        {"count 8x8", CountOptions(8, 8)},
        {"count 3x5 bypass", CountOptions(3, 5, true)},
        {"varying bypass", SizedOptions(CellSizing::kVarying, true)},
        {"varying max 6", SizedOptions(CellSizing::kVarying, false, 6)},
    };
    uint64_t seed = 40;
    for (Layout layout : {Layout::kSpread, Layout::kClustered}) {
        RandomSceneOptions so;
        so.nPrims = 300;
        so.seed = ++seed;
        so.layout = layout;
        so.degenerateFraction = 0.05;
        so.duplicateFraction = 0.1;
        so.axisAlignedFraction = 0.3;
        const Scene scene = testutil::RandomScene(so);
        for (const auto& [name, options] : configs) {
            for (int nBatches : {2, 3, 7}) {
                SCOPED_TRACE(name + ", " + std::to_string(nBatches) + " batches, seed " +
                             std::to_string(seed));
                ExpectInsertEqualsBuild(scene, options, RandomBatches(scene, nBatches, seed));
                if (HasFatalFailure()) return;
            }
        }
    }
}

// kFixed takes its cell size from the minimum coordinate spacing of the whole scene, not of
// the first batch. On the hand-made scene, A and B alone have spacing 2 on every axis; C
// (y = 0) brings the y spacing down to 1, so the x slices have 3 cells along y
// (ceil(2.00005 / 1)), where A and B alone would give 2 (ceil(2.00005 / 2)).
TEST(SetStructureInsert, FixedCellSizeComesFromTheWholeScene) {
    const Scene hand = HandScene();
    ExpectInsertEqualsBuild(hand, SizedOptions(CellSizing::kFixed), {{0, 1}, {2}});
    EXPECT_EQ(SetStructure(hand, SizedOptions(CellSizing::kFixed), {0, 1}).GetSlice(0, 0).grid.nu,
              3u);
    RandomSceneOptions so;
    so.nPrims = 60;
    so.seed = 41;
    so.axisAlignedFraction = 0.5;
    const Scene scene = testutil::RandomScene(so);
    for (int nBatches : {2, 3}) {
        SCOPED_TRACE(std::to_string(nBatches) + " batches");
        ExpectInsertEqualsBuild(scene, SizedOptions(CellSizing::kFixed),
                                RandomBatches(scene, nBatches, 41));
    }
}

TEST(SetStructureInsert, EmptyStartAndIdsToLeaveOut) {
    const Scene hand = HandScene();
    // From nothing: no slices, no cells; then everything.
    SetStructure set(hand, CountOptions(4, 2), std::vector<uint32_t>{});
    EXPECT_EQ(set.NumSlicesTotal(), 0u);
    EXPECT_EQ(set.Stats().cells, 0u);
    set.Insert({2, 0});
    set.Insert({1});
    ExpectSameStructure(set, SetStructure(hand, CountOptions(4, 2)));
    // Already inserted, and ids beyond the scene: nothing changes.
    set.Insert({0, 1, 2, 2, uint32_t(hand.NumPrims()), 1000});
    ExpectSameStructure(set, SetStructure(hand, CountOptions(4, 2)));
    EXPECT_EQ(set.Stats().duplicatesRemoved, 6u);
    EXPECT_EQ(set.Stats().entries, 18u);
}

}  // namespace
}  // namespace setmpi
