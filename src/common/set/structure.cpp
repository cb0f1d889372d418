#include "common/set/structure.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "common/geometry/primitives.h"
#include "common/set/marks.h"
#include "common/util/check.h"
#include "common/util/parallel_for.h"

namespace setmpi {
namespace {

// The raw float bounds of a primitive, not inflated, so coordinates shared by primitives (mesh
// vertices) give the same slice and deduplicate.
Aabb RawBounds(const Scene& scene, uint32_t id) {
    const PrimRef& p = scene.prims[id];
    Aabb b;
    switch (p.kind) {
        case PrimKind::kSphere: {
            const Sphere& s = scene.spheres[p.index];
            b.Extend(s.center - Vec3(s.radius));
            b.Extend(s.center + Vec3(s.radius));
            break;
        }
        case PrimKind::kTriangle: {
            const Triangle& t = scene.triangles[p.index];
            b.Extend(t.v0);
            b.Extend(t.v1);
            b.Extend(t.v2);
            break;
        }
        case PrimKind::kPolygon: {
            const Polygon& poly = scene.polygons[p.index];
            for (uint32_t i = 0; i < poly.nVertices; ++i) {
                b.Extend(scene.polygonVertices[poly.firstVertex + i]);
            }
            break;
        }
        case PrimKind::kCone:
            b = scene.primBounds[id];
            break;
    }
    return b;
}

// The smallest gap between sorted values (5.6.1.2 step 4) larger than `ignoreBelow`; 0 when
// there is none. Gaps up to `ignoreBelow` are the same coordinate seen through two faces moved
// outward in opposite directions (one object's upper face, another's lower face), not a
// feature the cells should resolve.
float MinSpacing(std::vector<float>& values, float ignoreBelow = 0.0f) {
    std::sort(values.begin(), values.end());
    float best = 0.0f;
    for (size_t i = 1; i < values.size(); ++i) {
        const float d = values[i] - values[i - 1];
        if (d > ignoreBelow && (best == 0.0f || d < best)) best = d;
    }
    return best;
}

// Whether extent x reaches into the open interior of box c (touching a face from outside
// leaves the interior blank).
bool ReachesInto(const Aabb& x, const Aabb& c) {
    return x.lo.x < c.hi.x && x.hi.x > c.lo.x && x.lo.y < c.hi.y && x.hi.y > c.lo.y &&
           x.lo.z < c.hi.z && x.hi.z > c.lo.z;
}

// Cells along one axis of extent `extent` for a wished cell size, within [1, maxCells].
uint32_t CellsFor(float extent, float wishedSize, int maxCells) {
    if (!(extent > 0.0f) || !(wishedSize > 0.0f)) return 1;
    const double n = std::ceil(double(extent) / double(wishedSize));
    return uint32_t(std::clamp(n, 1.0, double(maxCells)));
}

}  // namespace

CellGrid MakeCellGrid(float u0, float u1, float v0, float v1, uint32_t nu, uint32_t nv) {
    CellGrid g;
    g.u0 = u0;
    g.v0 = v0;
    g.nu = nu;
    g.nv = nv;
    const float eu = std::max(u1 - u0, 0.0f), ev = std::max(v1 - v0, 0.0f);
    g.du = eu > 0.0f ? eu / float(nu) : 1.0f;
    g.dv = ev > 0.0f ? ev / float(nv) : 1.0f;
    g.invDu = 1.0f / g.du;
    g.invDv = 1.0f / g.dv;
    return g;
}

void SliceIndex::Build(const std::vector<float>& positions, float lo, float hi,
                       size_t maxBuckets) {
    const size_t n = std::max<size_t>(1, std::min(maxBuckets, 2 * positions.size() + 1));
    lo_ = lo;
    const float width = (hi > lo) ? (hi - lo) / float(n) : 1.0f;
    invWidth_ = 1.0f / width;
    first_.assign(n, 0);
    size_t k = 0;
    for (size_t i = 0; i < n; ++i) {
        const float start = lo + float(i) * width;
        while (k < positions.size() && positions[k] < start) ++k;
        first_[i] = uint32_t(k);
    }
}

uint32_t SliceIndex::FirstAtOrAbove(const std::vector<float>& positions, float x,
                                    uint64_t& steps) const {
    const size_t b = CellGrid::ClampedFloor((x - lo_) * invWidth_, uint32_t(first_.size() - 1));
    uint32_t k = first_[b];
    const uint32_t n = uint32_t(positions.size());
    // A crowded bucket (clustered slices: balls has thousands in a few buckets) is searched
    // by bisection, so a lookup stays O(log) however the slices bunch; the stepping below
    // then finds nothing left to do, or absorbs rounding in the bucket's computation.
    const uint32_t bucketEnd = b + 1 < first_.size() ? first_[b + 1] : n;
    if (bucketEnd > k + kSteppedSlices) {
        uint32_t lo = k, hi = bucketEnd;  // the answer lies in [lo, hi] if b is right
        while (lo < hi) {
            const uint32_t mid = lo + (hi - lo) / 2;
            if (positions[mid] < x) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
            ++steps;
        }
        k = lo;
    }
    // Method 1: step until positions[k-1] < x <= positions[k]. The bucket's entry is exact
    // for its start; rounding in the bucket computation is absorbed by stepping both ways.
    while (k < n && positions[k] < x) {
        ++k;
        ++steps;
    }
    while (k > 0 && positions[k - 1] >= x) {
        --k;
        ++steps;
    }
    return k;
}

namespace {

std::vector<uint32_t> AllNonDegenerate(const Scene& scene) {
    std::vector<uint32_t> ids;
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        if (!(scene.prims[id].flags & kDegenerate)) ids.push_back(id);
    }
    return ids;
}

// The order of a slice's new entries: by position, then primitive. A position several faces
// share keeps the first one's float (0.0 and -0.0 compare equal).
void SortEntries(std::vector<std::pair<float, SliceEntry>>& adds) {
    std::sort(adds.begin(), adds.end(), [](const auto& x, const auto& y) {
        return x.first < y.first || (x.first == y.first && x.second.primId < y.second.primId);
    });
}

// How many different values `v` holds (0.0 and -0.0 one value; no NaN), by a radix sort of
// their bits in the float order: three passes of 11 bits, several times std::sort's speed on
// the millions of extent coordinates of a large scene.
size_t DistinctFloats(const std::vector<float>& v) {
    std::vector<uint32_t> keys(v.size()), tmp(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
        const float x = v[i] == 0.0f ? 0.0f : v[i];
        uint32_t b;
        std::memcpy(&b, &x, sizeof b);
        keys[i] = (b & 0x80000000u) ? ~b : (b | 0x80000000u);  // ascending as the floats
    }
    for (int shift = 0; shift < 33; shift += 11) {
        uint32_t count[2049] = {};
        for (uint32_t k : keys) ++count[((k >> shift) & 2047u) + 1];
        for (int d = 0; d < 2048; ++d) count[d + 1] += count[d];
        for (uint32_t k : keys) tmp[count[(k >> shift) & 2047u]++] = k;
        keys.swap(tmp);
    }
    size_t distinct = 0;
    for (size_t i = 0; i < keys.size(); ++i) distinct += i == 0 || keys[i] != keys[i - 1];
    return distinct;
}

}  // namespace

template <typename F>
void SetStructure::ForEachSlicePosition(uint32_t id, int a, F&& f) const {
    const Aabb& x = extents_[id];
    f(x.lo[a], uint8_t(0));
    if (x.hi[a] != x.lo[a]) f(x.hi[a], uint8_t(0));
    const PrimRef& p = scene_.prims[id];
    if ((options_.marking & kMarkSphere) && p.kind == PrimKind::kSphere) {
        f(scene_.spheres[p.index].center[a], kEntryCentral);
    }
}

SetStructure::SetStructure(const Scene& scene, const SetOptions& options)
    : SetStructure(scene, options, AllNonDegenerate(scene)) {}

SetStructure::SetStructure(const Scene& scene, const SetOptions& options,
                           const std::vector<uint32_t>& initialIds)
    : SetStructure(scene, options, DeferSlices{}) {
    BuildSlicesOver(initialIds);
}

void SetStructure::BuildSlices() {
    if (slicesBuilt_) return;
    BuildSlicesOver(std::vector<uint32_t>(std::move(insertedIds_)));
}

void SetStructure::PlaceSlicePositions() {
    CHECK(!slicesBuilt_);
    std::vector<std::pair<float, SliceEntry>> perAxis[3];
    for (uint32_t id : insertedIds_) AddPrimitiveEntries(id, perAxis);
    stats_.duplicatesRemoved = 0;
    for (int a = 0; a < 3; ++a) {
        auto& adds = perAxis[a];
        SortEntries(adds);  // Insert's order, so the same float stands for a shared position
        std::vector<float> positions;
        positions.reserve(adds.size());
        for (const auto& e : adds) {
            if (positions.empty() || positions.back() != e.first) positions.push_back(e.first);
        }
        stats_.duplicatesRemoved += adds.size() - positions.size();
        stats_.slices[a] = positions.size();
        positions_[a] = std::move(positions);
    }
}

void SetStructure::CountSlicePositions(int threads) {
    CHECK(!slicesBuilt_);
    // PlaceSlicePositions' counts without its positions: the same floats per axis, sorted,
    // counted where they change (0.0 and -0.0 are one slice there too).
    size_t duplicates[3] = {0, 0, 0};
    ParallelParts(3, std::min(3, std::max(1, threads)), [&](size_t b, size_t e, int) {
        for (size_t a = b; a < e; ++a) {
            std::vector<float> pos;
            pos.reserve(2 * insertedIds_.size());
            for (uint32_t id : insertedIds_) {
                ForEachSlicePosition(id, int(a), [&](float position, uint8_t) { pos.push_back(position); });
            }
            const size_t distinct = DistinctFloats(pos);
            stats_.slices[a] = distinct;
            duplicates[a] = pos.size() - distinct;
        }
    });
    stats_.duplicatesRemoved = duplicates[0] + duplicates[1] + duplicates[2];
}

void SetStructure::BuildSlicesOver(const std::vector<uint32_t>& ids) {
    const auto t0 = std::chrono::steady_clock::now();
    // Insert builds the slices of what is not inserted yet: start from nothing (positions
    // PlaceSlicePositions may have placed included).
    for (int a = 0; a < 3; ++a) positions_[a].clear();
    stats_.duplicatesRemoved = 0;
    insertedIds_.clear();
    extents_.assign(scene_.NumPrims(), Aabb{});
    slicesBuilt_ = true;
    Insert(ids);
    stats_.buildSeconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

SetStructure::SetStructure(const Scene& scene, const SetOptions& options, DeferSlices)
    : scene_(scene), options_(options) {
    const auto t0 = std::chrono::steady_clock::now();
    box_ = scene.bounds;
    if (box_.Empty()) box_ = Aabb{Vec3(-1.0f), Vec3(1.0f)};
    const Vec3 e = box_.Extent();
    scale_ = std::max(std::max(std::max(e.x, e.y), std::max(e.z, 1e-30f)), options.minScale);
    // The structure's box holds every inflated face.
    for (int a = 0; a < 3; ++a) {
        box_.lo[a] = InflateLo(box_.lo[a]);
        box_.hi[a] = InflateHi(box_.hi[a]);
    }

    const std::vector<uint32_t> ids = AllNonDegenerate(scene);
    if (options_.sizing == CellSizing::kFixed) {
        // 5.6.1.2: the minimum spacing of all extent coordinates, per axis.
        for (int a = 0; a < 3; ++a) {
            std::vector<float> coords;
            coords.reserve(ids.size() * 2);
            for (uint32_t id : ids) {
                const Aabb b = RawBounds(scene, id);
                coords.push_back(b.lo[a]);
                coords.push_back(b.hi[a]);
            }
            minSpacing_[a] = MinSpacing(coords);
        }
    }
    insertedIds_ = ids;
    extents_.resize(scene_.NumPrims());
    for (uint32_t id : ids) extents_[id] = ExtentOf(id);
    slicesBuilt_ = false;
    stats_.buildSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Aabb SetStructure::ExtentOf(uint32_t id) const { return InflateBox(RawBounds(scene_, id)); }

Aabb SetStructure::InflateBox(const Aabb& raw) const {
    Aabb f;
    for (int a = 0; a < 3; ++a) {
        f.lo[a] = InflateLo(raw.lo[a]);
        f.hi[a] = InflateHi(raw.hi[a]);
    }
    return f;
}

void SetStructure::AddPrimitiveEntries(uint32_t id,
                                       std::vector<std::pair<float, SliceEntry>> perAxis[3]) {
    const Aabb& f = extents_[id];
    for (int a = 0; a < 3; ++a) {
        const int u = AxisU(a), v = AxisV(a);
        SliceEntry e;
        e.primId = id;
        e.u0 = f.lo[u];
        e.u1 = f.hi[u];
        e.v0 = f.lo[v];
        e.v1 = f.hi[v];
        ForEachSlicePosition(id, a, [&](float position, uint8_t marks) {
            e.marks = marks;
            perAxis[a].emplace_back(position, e);
        });
    }
}

void SetStructure::Insert(const std::vector<uint32_t>& requested) {
    BuildSlices();  // an insertion rebuilds slices, so they must be there
    std::vector<uint32_t> primIds;
    for (uint32_t id : requested) {
        if (id < scene_.NumPrims() && !(scene_.prims[id].flags & kDegenerate) &&
            !std::binary_search(insertedIds_.begin(), insertedIds_.end(), id)) {
            primIds.push_back(id);
        }
    }
    std::sort(primIds.begin(), primIds.end());
    primIds.erase(std::unique(primIds.begin(), primIds.end()), primIds.end());
    std::vector<uint32_t> merged;
    std::merge(insertedIds_.begin(), insertedIds_.end(), primIds.begin(), primIds.end(),
               std::back_inserter(merged));
    insertedIds_ = std::move(merged);
    extents_.resize(scene_.NumPrims());
    for (uint32_t id : primIds) extents_[id] = ExtentOf(id);
    std::vector<std::pair<float, SliceEntry>> perAxis[3];
    for (uint32_t id : primIds) AddPrimitiveEntries(id, perAxis);
    const bool firstBuild = insertedIds_.size() == primIds.size();
    std::vector<float> oldPositions[3];
    std::vector<uint8_t> touchedSlices[3];

    for (int a = 0; a < 3; ++a) {
        auto& adds = perAxis[a];
        SortEntries(adds);
        // Merge the new positions into the sorted, deduplicated slice list.
        std::vector<float> merged;
        std::vector<Slice> slices;
        merged.reserve(positions_[a].size() + adds.size());
        slices.reserve(positions_[a].size() + adds.size());
        std::vector<uint8_t> touched;
        size_t i = 0, j = 0;
        while (i < positions_[a].size() || j < adds.size()) {
            float pos;
            if (j >= adds.size() || (i < positions_[a].size() && positions_[a][i] <= adds[j].first)) {
                pos = positions_[a][i];
            } else {
                pos = adds[j].first;
            }
            bool isTouched = false;
            if (i < positions_[a].size() && positions_[a][i] == pos) {
                slices.push_back(std::move(slices_[a][i]));
                ++i;
            } else {
                Slice s;
                s.axis = uint8_t(a);
                s.position = pos;
                slices.push_back(std::move(s));
                isTouched = true;
            }
            Slice& s = slices.back();
            while (j < adds.size() && adds[j].first == pos) {
                s.entries.push_back(adds[j].second);
                isTouched = true;
                ++j;
            }
            merged.push_back(pos);
            touched.push_back(isTouched ? 1 : 0);
        }
        // Duplicates removed: faces that landed on a slice another face already defined.
        const size_t created = merged.size() - positions_[a].size();
        stats_.duplicatesRemoved += adds.size() - created;
        // The walks find slices by binary search and step from one to the next (5.6.1).
        for (size_t k = 1; k < merged.size(); ++k) CHECK_LT(merged[k - 1], merged[k]);
        CHECK_EQ(merged.size(), slices.size());
        oldPositions[a] = std::move(positions_[a]);
        touchedSlices[a] = touched;
        positions_[a] = std::move(merged);
        slices_[a] = std::move(slices);
        for (size_t k = 0; k < slices_[a].size(); ++k) {
            if (touched[k]) BuildSliceCells(slices_[a][k]);
        }
    }
    RebuildIndex();
    // The bypasses serve the slice walk only (the column walk never meets an empty cell).
    const bool sliceWalk = options_.walk == SetWalk::kSlices;
    if (options_.blankBypass && sliceWalk) {
        if (firstBuild) {
            MarkBlankVolumes();
        } else {
            UpdateBlankVolumes(primIds, oldPositions, touchedSlices);
        }
    }
    if (sliceWalk) BuildEmptySkips();
    UpdateStats();
}

void SetStructure::BuildEmptySkips() {
    for (int a = 0; a < 3; ++a) {
        ColumnIndex& ci = columns_[a];
        ci = ColumnIndex{};
        if (!options_.emptySkip || slices_[a].empty()) continue;
        const int u = AxisU(a), v = AxisV(a);
        const uint32_t n = uint32_t(std::max(1, options_.skipColumns));
        ci.grid = MakeCellGrid(box_.lo[u], box_.hi[u], box_.lo[v], box_.hi[v], n, n);
        const size_t nCols = ci.grid.NumCells();
        ci.start.assign(nCols + 1, 0);
        std::vector<uint32_t> last(nCols, UINT32_MAX);
        for (int pass = 0; pass < 2; ++pass) {
            std::vector<uint32_t> fill;
            if (pass == 1) {
                for (size_t c = 0; c < nCols; ++c) ci.start[c + 1] += ci.start[c];
                ci.slices.assign(ci.start[nCols], 0);
                fill.assign(ci.start.begin(), ci.start.end() - 1);
                std::fill(last.begin(), last.end(), UINT32_MAX);
            }
            for (uint32_t k = 0; k < slices_[a].size(); ++k) {
                for (const SliceEntry& e : slices_[a][k].entries) {
                    uint32_t i0, i1, j0, j1;
                    ci.grid.RangeU(e.u0, e.u1, i0, i1);
                    ci.grid.RangeV(e.v0, e.v1, j0, j1);
                    for (uint32_t j = j0; j <= j1; ++j) {
                        for (uint32_t i = i0; i <= i1; ++i) {
                            const size_t c = size_t(j) * n + i;
                            if (last[c] == k) continue;  // this slice is listed already
                            last[c] = k;
                            if (pass == 0) {
                                ++ci.start[c + 1];
                            } else {
                                ci.slices[fill[c]++] = k;
                            }
                        }
                    }
                }
            }
        }
    }
}

void SetStructure::FindBlank(const uint32_t rootLo[3], const uint32_t rootHi[3],
                             const std::vector<uint32_t>& rootIds) {
    // Breadth first, so that a node budget, when it runs out, leaves the tree equally deep
    // everywhere rather than deep in one corner.
    struct Node {
        uint32_t lo[3], hi[3];
        std::vector<uint32_t> ids;
    };
    std::vector<Node> level(1);
    for (int a = 0; a < 3; ++a) {
        level[0].lo[a] = rootLo[a];
        level[0].hi[a] = rootHi[a];
    }
    level[0].ids = rootIds;
    for (int depth = 0; !level.empty(); ++depth) {
        std::vector<Node> nextLevel;
        for (Node& node : level) {
            // The objects whose extent reaches into the open interior of this box of slices.
            // An extent that only touches a face from outside leaves the interior blank: a
            // ray inside the interior is inside no extent, and the box's faces are crossings
            // the walk still makes.
            Aabb cube;
            for (int a = 0; a < 3; ++a) {
                cube.lo[a] = positions_[a][node.lo[a]];
                cube.hi[a] = positions_[a][node.hi[a]];
            }
            std::vector<uint32_t> inside;
            bool contained = false;
            for (uint32_t id : node.ids) {
                const Aabb& x = extents_[id];
                if (ReachesInto(x, cube)) {
                    // Step 4.1: a cube inside one extent is occupied through and through.
                    if (x.lo.x <= cube.lo.x && x.hi.x >= cube.hi.x && x.lo.y <= cube.lo.y &&
                        x.hi.y >= cube.hi.y && x.lo.z <= cube.lo.z && x.hi.z >= cube.hi.z) {
                        contained = true;
                        break;
                    }
                    inside.push_back(id);
                }
            }
            if (contained) continue;
            if (inside.empty()) {
                BlankBox b;
                for (int a = 0; a < 3; ++a) {
                    b.lo[a] = node.lo[a];
                    b.hi[a] = node.hi[a];
                }
                blank_.push_back(b);
                continue;
            }
            // Split at the centre slice of every axis that still has one inside (at least
            // three slices); an axis with two keeps its range.
            bool canSplit[3];
            bool any = false;
            for (int a = 0; a < 3; ++a) {
                canSplit[a] = node.hi[a] - node.lo[a] >= 2;
                any |= canSplit[a];
            }
            if (!any || depth >= options_.blankMaxDepth || blankNodesLeft_ < 8) continue;
            blankNodesLeft_ -= 8;
            uint32_t mid[3];
            for (int a = 0; a < 3; ++a) mid[a] = node.lo[a] + (node.hi[a] - node.lo[a]) / 2;
            for (int child = 0; child < 8; ++child) {
                Node c;
                bool skip = false;
                for (int a = 0; a < 3; ++a) {
                    const bool upper = (child >> a) & 1;
                    if (!canSplit[a]) {
                        if (upper) skip = true;
                        c.lo[a] = node.lo[a];
                        c.hi[a] = node.hi[a];
                    } else {
                        c.lo[a] = upper ? mid[a] : node.lo[a];
                        c.hi[a] = upper ? node.hi[a] : mid[a];
                    }
                }
                if (skip) continue;
                c.ids = inside;
                nextLevel.push_back(std::move(c));
            }
        }
        level = std::move(nextLevel);
    }
}

void SetStructure::MarkBlankVolumes() {
    blank_.clear();
    for (int a = 0; a < 3; ++a) {
        for (Slice& s : slices_[a]) {
            s.blankStart.clear();
            s.blankIds.clear();
            s.blankStartDown.clear();
            s.blankIdsDown.clear();
        }
    }
    if (positions_[0].size() < 2 || positions_[1].size() < 2 || positions_[2].size() < 2) return;
    const std::vector<uint32_t>& ids = insertedIds_;
    blankNodesLeft_ = options_.blankNodesPerObject * ids.size() + 4096;
    uint32_t lo[3] = {0, 0, 0};
    uint32_t hi[3] = {uint32_t(positions_[0].size() - 1), uint32_t(positions_[1].size() - 1),
                      uint32_t(positions_[2].size() - 1)};
    FindBlank(lo, hi, ids);

    MarkBlankFaces(nullptr);
}

void SetStructure::UpdateBlankVolumes(const std::vector<uint32_t>& newIds,
                                       const std::vector<float> oldPositions[3],
                                       const std::vector<uint8_t> touchedSlices[3]) {
    // The slices to mark again: the new ones and those with new faces (touchedSlices), and
    // those holding a face of a box that dies or is born here.
    std::vector<uint8_t> remark[3];
    for (int a = 0; a < 3; ++a) remark[a] = touchedSlices[a];
    auto flagFaces = [&](const BlankBox& b) {
        for (int a = 0; a < 3; ++a) {
            remark[a][b.lo[a]] = 1;
            remark[a][b.hi[a]] = 1;
        }
    };
    // Renumber: every old slice keeps its position, so its new index is where that position
    // now lies.
    auto newIndex = [&](int a, uint32_t k) {
        const auto it = std::lower_bound(positions_[a].begin(), positions_[a].end(),
                                         oldPositions[a][k]);
        return uint32_t(it - positions_[a].begin());
    };
    const size_t before = blank_.size();
    for (size_t bi = 0; bi < before; ++bi) {
        BlankBox& b = blank_[bi];
        if (!b.live) continue;
        for (int a = 0; a < 3; ++a) {
            b.lo[a] = newIndex(a, b.lo[a]);
            b.hi[a] = newIndex(a, b.hi[a]);
        }
        // A box stays blank unless a new extent reaches into its open interior; a new slice
        // through it changes nothing (the walk still jumps from face to face).
        Aabb cube;
        for (int a = 0; a < 3; ++a) {
            cube.lo[a] = positions_[a][b.lo[a]];
            cube.hi[a] = positions_[a][b.hi[a]];
        }
        const bool reached = std::any_of(newIds.begin(), newIds.end(), [&](uint32_t id) {
            return ReachesInto(extents_[id], cube);
        });
        if (!reached) continue;
        b.live = false;
        flagFaces(b);
        // Search the dead box's volume again, with every object that reaches into it.
        std::vector<uint32_t> ids;
        for (uint32_t id : insertedIds_) {
            if (ReachesInto(extents_[id], cube)) ids.push_back(id);
        }
        blankNodesLeft_ = options_.blankNodesPerObject * ids.size() + 512;
        const BlankBox dead = b;  // FindBlank may grow blank_ and move b
        FindBlank(dead.lo, dead.hi, ids);
    }
    for (size_t bi = before; bi < blank_.size(); ++bi) flagFaces(blank_[bi]);
    MarkBlankFaces(remark);
}

void SetStructure::MarkBlankFaces(const std::vector<uint8_t>* only) {
    // Step 5: mark the cells of each blank box's six faces with a pointer to the box.
    struct Face {
        float u0, u1, v0, v1;
        uint32_t box;
        bool up;  // the box's lower face: entered by rays going up the axis
    };
    std::vector<std::vector<Face>> perSlice[3];
    for (int a = 0; a < 3; ++a) perSlice[a].resize(slices_[a].size());
    for (uint32_t bi = 0; bi < blank_.size(); ++bi) {
        const BlankBox& b = blank_[bi];
        if (!b.live) continue;
        for (int a = 0; a < 3; ++a) {
            const int u = AxisU(a), v = AxisV(a);
            Face f{positions_[u][b.lo[u]], positions_[u][b.hi[u]], positions_[v][b.lo[v]],
                   positions_[v][b.hi[v]], bi, true};
            perSlice[a][b.lo[a]].push_back(f);
            f.up = false;
            perSlice[a][b.hi[a]].push_back(f);
        }
    }
    for (int a = 0; a < 3; ++a) {
        for (size_t k = 0; k < slices_[a].size(); ++k) {
            if (only && !only[a][k]) continue;
            Slice& s = slices_[a][k];
            s.blankStart.clear();
            s.blankIds.clear();
            s.blankStartDown.clear();
            s.blankIdsDown.clear();
            const auto& faces = perSlice[a][k];
            if (faces.empty()) continue;
            float u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
            for (const Face& f : faces) {
                u0 = std::min(u0, f.u0);
                u1 = std::max(u1, f.u1);
                v0 = std::min(v0, f.v0);
                v1 = std::max(v1, f.v1);
            }
            const uint32_t n = uint32_t(std::clamp(
                std::ceil(2.0 * std::sqrt(double(faces.size()))), 1.0,
                double(options_.maxCellsPerAxis)));
            s.blankGrid = MakeCellGrid(u0, u1, v0, v1, n, n);
            const CellGrid& g = s.blankGrid;
            // One list per side, so a ray looks only at the faces it can enter.
            for (int side = 0; side < 2; ++side) {
                std::vector<uint32_t>& start = side == 0 ? s.blankStart : s.blankStartDown;
                std::vector<uint32_t>& ids = side == 0 ? s.blankIds : s.blankIdsDown;
                start.assign(g.NumCells() + 1, 0);
                for (int pass = 0; pass < 2; ++pass) {
                    std::vector<uint32_t> fill;
                    if (pass == 1) {
                        for (size_t c = 0; c < g.NumCells(); ++c) start[c + 1] += start[c];
                        ids.assign(start[g.NumCells()], 0);
                        fill.assign(start.begin(), start.end() - 1);
                    }
                    for (const Face& f : faces) {
                        if (f.up != (side == 0)) continue;
                        uint32_t i0, i1, j0, j1;
                        g.RangeU(f.u0, f.u1, i0, i1);
                        g.RangeV(f.v0, f.v1, j0, j1);
                        for (uint32_t j = j0; j <= j1; ++j) {
                            for (uint32_t i = i0; i <= i1; ++i) {
                                const size_t c = size_t(j) * g.nu + i;
                                if (pass == 0) {
                                    ++start[c + 1];
                                } else {
                                    ids[fill[c]++] = f.box;
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

namespace {

// Node `at` of the quadtree over [i0, i1) x [j0, j1) of the array's offsets `start`; `compact`
// numbers the non-empty cells.
void FillQuad(Slice& s, const std::vector<uint32_t>& start, const std::vector<uint32_t>& compact,
              size_t at, uint32_t i0, uint32_t i1, uint32_t j0, uint32_t j1) {
    bool any = false;
    for (uint32_t j = j0; j < j1 && !any; ++j) {
        for (uint32_t i = i0; i < i1 && !any; ++i) {
            const size_t c = size_t(j) * s.grid.nu + i;
            any = start[c] != start[c + 1];
        }
    }
    if (!any) {
        s.quad[at] = Slice::kQuadLeaf | Slice::kQuadEmpty;
        return;
    }
    if (i1 - i0 == 1 && j1 - j0 == 1) {
        s.quad[at] = Slice::kQuadLeaf | compact[size_t(j0) * s.grid.nu + i0];
        return;
    }
    const uint32_t first = uint32_t(s.quad.size());
    s.quad.resize(first + 4);
    s.quad[at] = first;
    const uint32_t im = Slice::QuadSplit(i0, i1), jm = Slice::QuadSplit(j0, j1);
    FillQuad(s, start, compact, first + 0, i0, im, j0, jm);
    FillQuad(s, start, compact, first + 1, im, i1, j0, jm);
    FillQuad(s, start, compact, first + 2, i0, im, jm, j1);
    FillQuad(s, start, compact, first + 3, im, i1, jm, j1);
}

}  // namespace

void SetStructure::BuildQuadtree(Slice& s) {
    // The lists stay where they are (empty cells take no room in ids): only the offsets
    // change, to those of the non-empty cells, which the quadtree's leaves name.
    const std::vector<uint32_t> start = std::move(s.cellStart);
    const size_t nCells = s.grid.NumCells();
    std::vector<uint32_t> compact(nCells, 0);
    s.cellStart.clear();
    for (size_t c = 0; c < nCells; ++c) {
        if (start[c] == start[c + 1]) continue;
        compact[c] = uint32_t(s.cellStart.size());
        s.cellStart.push_back(start[c]);
    }
    s.cellStart.push_back(start[nCells]);
    s.quad.assign(1, 0);
    FillQuad(s, start, compact, 0, 0, s.grid.nu, 0, s.grid.nv);
    s.quad.shrink_to_fit();
}

void SetStructure::BuildSliceCells(Slice& s) const {
    const int a = s.axis, u = AxisU(a), v = AxisV(a);
    std::sort(s.entries.begin(), s.entries.end(),
              [](const SliceEntry& x, const SliceEntry& y) { return x.primId < y.primId; });
    switch (options_.sizing) {
        case CellSizing::kCount:
            s.grid = MakeCellGrid(box_.lo[u], box_.hi[u], box_.lo[v], box_.hi[v],
                              uint32_t(std::max(1, options_.cellsU)),
                              uint32_t(std::max(1, options_.cellsV)));
            break;
        case CellSizing::kFixed: {
            const float eu = box_.hi[u] - box_.lo[u], ev = box_.hi[v] - box_.lo[v];
            s.grid = MakeCellGrid(box_.lo[u], box_.hi[u], box_.lo[v], box_.hi[v],
                              CellsFor(eu, minSpacing_[u], options_.maxCellsPerAxis),
                              CellsFor(ev, minSpacing_[v], options_.maxCellsPerAxis));
            break;
        }
        case CellSizing::kVarying: {
            // 5.6.1.3: over the objects on this slice only, and over the rectangle they cover.
            float u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
            std::vector<float> us, vs;
            for (const SliceEntry& e : s.entries) {
                u0 = std::min(u0, e.u0);
                u1 = std::max(u1, e.u1);
                v0 = std::min(v0, e.v0);
                v1 = std::max(v1, e.v1);
                us.push_back(e.u0);
                us.push_back(e.u1);
                vs.push_back(e.v0);
                vs.push_back(e.v1);
            }
            if (s.entries.empty()) {
                u0 = u1 = box_.lo[u];
                v0 = v1 = box_.lo[v];
            }
            // Twice the outward move of a face at the scene's scale, plus the coordinates'.
            const float ignore = 4.0f * kFaceRel * (scale_ + std::max(std::abs(u0), std::abs(u1)) +
                                                    std::max(std::abs(v0), std::abs(v1)));
            s.grid = MakeCellGrid(u0, u1, v0, v1,
                              CellsFor(u1 - u0, MinSpacing(us, ignore), options_.maxCellsPerAxis),
                              CellsFor(v1 - v0, MinSpacing(vs, ignore), options_.maxCellsPerAxis));
            break;
        }
    }
    // Counting pass, then fill: the object lists of all cells in one array.
    const size_t nCells = s.grid.NumCells();
    s.cellStart.assign(nCells + 1, 0);
    for (const SliceEntry& e : s.entries) {
        uint32_t i0, i1, j0, j1;
        s.grid.RangeU(e.u0, e.u1, i0, i1);
        s.grid.RangeV(e.v0, e.v1, j0, j1);
        DCHECK_LE(i0, i1);
        DCHECK_LT(i1, s.grid.nu);
        DCHECK_LE(j0, j1);
        DCHECK_LT(j1, s.grid.nv);
        for (uint32_t j = j0; j <= j1; ++j) {
            for (uint32_t i = i0; i <= i1; ++i) ++s.cellStart[size_t(j) * s.grid.nu + i + 1];
        }
    }
    for (size_t c = 0; c < nCells; ++c) s.cellStart[c + 1] += s.cellStart[c];
    s.ids.assign(s.cellStart[nCells], 0);
    s.marks.assign(s.cellStart[nCells], 0);
    s.entryOf.assign(s.cellStart[nCells], 0);
    std::vector<uint32_t> fill(s.cellStart.begin(), s.cellStart.end() - 1);
    for (uint32_t ei = 0; ei < s.entries.size(); ++ei) {
        const SliceEntry& e = s.entries[ei];
        uint32_t i0, i1, j0, j1;
        s.grid.RangeU(e.u0, e.u1, i0, i1);
        s.grid.RangeV(e.v0, e.v1, j0, j1);
        for (uint32_t j = j0; j <= j1; ++j) {
            for (uint32_t i = i0; i <= i1; ++i) {
                const uint32_t at = fill[size_t(j) * s.grid.nu + i]++;
                s.ids[at] = e.primId;
                s.marks[at] = e.marks;
                s.entryOf[at] = ei;
            }
        }
    }
    // Every cell filled exactly to where the next begins.
    for (size_t c = 0; c < nCells; ++c) DCHECK_EQ(fill[c], s.cellStart[c + 1]);
    if (options_.cellStore == CellStore::kQuadtree) BuildQuadtree(s);
}

void SetStructure::RebuildIndex() {
    for (int a = 0; a < 3; ++a) {
        index_[a].Build(positions_[a], box_.lo[a], box_.hi[a], size_t(1) << 20);
    }
}

void SetStructure::UpdateStats() {
    stats_.cells = stats_.emptyCells = stats_.entries = stats_.references = 0;
    for (int a = 0; a < 3; ++a) {
        stats_.slices[a] = slices_[a].size();
        for (const Slice& s : slices_[a]) {
            stats_.cells += s.grid.NumCells();
            uint64_t levels = 0;
            for (uint32_t j = 0; j < s.grid.nv; ++j) {
                for (uint32_t i = 0; i < s.grid.nu; ++i) {
                    uint32_t begin, end;
                    s.CellRange(i, j, begin, end, levels);
                    stats_.emptyCells += begin == end;
                }
            }
            stats_.entries += s.entries.size();
            stats_.references += s.ids.size();
        }
    }
    stats_.blankBoxes = size_t(std::count_if(blank_.begin(), blank_.end(),
                                             [](const BlankBox& b) { return b.live; }));
    stats_.blankMarks = 0;
    for (int a = 0; a < 3; ++a) {
        for (const Slice& s : slices_[a]) {
            stats_.blankMarks += s.blankIds.size() + s.blankIdsDown.size();
        }
    }
    stats_.bytes = Bytes();
}

size_t SetStructure::Bytes() const {
    size_t b = extents_.size() * sizeof(Aabb);
    for (int a = 0; a < 3; ++a) {
        b += positions_[a].size() * sizeof(float) + index_[a].Bytes() + columns_[a].Bytes() +
             blank_.size() * sizeof(BlankBox);
        for (const Slice& s : slices_[a]) b += s.Bytes();
    }
    return b;
}

size_t EstimateSetBytes(const Scene& scene, const SetOptions& options) {
    // Six faces per object, each at most one slice. The fixed and varying sizings give a
    // slice at most maxCellsPerAxis^2 cells, but on the SPD scenes they average 10-100 (mount_8:
    // 80 over 131k slices): bounding by the maximum would refuse runs that need a fiftieth of
    // it, so the estimate takes 256 cells a slice, several times the measured average. A scene
    // far denser than that may pass the guard and still fit: the guard is a first check,
    // not a promise.
    const size_t n = scene.NumPrims();
    const size_t cellsPerSlice =
        options.sizing == CellSizing::kCount
            ? size_t(std::max(1, options.cellsU)) * size_t(std::max(1, options.cellsV))
            : std::min<size_t>(256, size_t(options.maxCellsPerAxis) * size_t(options.maxCellsPerAxis));
    const size_t faces = 6 * n;
    const size_t perSlice = sizeof(Slice) + (cellsPerSlice + 1) * sizeof(uint32_t);
    const size_t perFace = sizeof(SliceEntry) + 5 * std::min<size_t>(cellsPerSlice, 64);
    // The brick walk builds no slices (until a ray from far outside needs them, which the
    // guard does not foresee): its records (a face in a few boxes, measured 300-650 bytes a
    // primitive on the SPD scenes, meshes and terrains) and grids, twice over for safety.
    const size_t slices = options.walk == SetWalk::kBricks ? 0 : faces * (perSlice + perFace);
    const size_t bricks = options.walk == SetWalk::kBricks ? n * 1280 : 0;
    // The extents and the Initial_List bins (at most 2^21).
    return slices + bricks + n * sizeof(Aabb) + 3 * (size_t(1) << 20) * sizeof(uint32_t) +
           (size_t(1) << 21) * sizeof(uint32_t);
}

}  // namespace setmpi
