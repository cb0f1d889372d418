#include "common/set/tracer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/set/brick_walk.h"
#include "common/geometry/primitives.h"
#include "common/set/ray_frame.h"
#include "common/util/walk_log.h"

namespace setmpi {

SetTracer::SetTracer(const Scene& scene, const SetOptions& options)
    : scene_(scene), set_(scene, options, SetStructure::DeferSlices{}) {
    // The brick walk reads the extents' faces from the bricks: the slices' cells wait for the
    // first ray that needs the slice walk (from far outside the scene), which most renders
    // never trace. Their positions are counted, for the statistics.
    if (options.walk == SetWalk::kBricks) {
        set_.CountSlicePositions(options.buildThreads);
    } else {
        set_.BuildSlices();
    }
    RebuildWalkIndexes();
}

SetTracer::SetTracer(const Scene& scene, const SetOptions& options,
                     const std::vector<uint32_t>& initialIds)
    : scene_(scene), set_(scene, options, initialIds) {
    RebuildWalkIndexes();
}

SetTracer::SetTracer(const Scene& scene, const SetOptions& options, SetStructure::DeferSlices)
    : scene_(scene), set_(scene, options, SetStructure::DeferSlices{}) {
    if (options.walk != SetWalk::kBricks) set_.BuildSlices();
    RebuildWalkIndexes();
}

SetTracer::SetTracer(const Scene& scene, const SetOptions& options, SetStructure::DeferSlices,
                     BrickGrid grid)
    : scene_(scene), set_(scene, options, SetStructure::DeferSlices{}) {
    if (options.walk != SetWalk::kBricks) set_.BuildSlices();
    RebuildWalkIndexes(grid);
}

double SetTracer::SampledBrickCost() const {
    return SampleBrickCost(ExtentPieces(set_, set_.Options().marking & kMarkNew));
}

SetTracer::SetTracer(const Scene& scene, const SetOptions& options, BrickIndex bricks,
                     BrickGrid chosenGrid, std::unique_ptr<ExtentLocator> locator)
    : scene_(scene), set_(scene, options, SetStructure::DeferSlices{}) {
    if (options.walk != SetWalk::kBricks) set_.BuildSlices();
    if (locator) {
        marks_ = SetMarks(scene_, set_.Options().marking);
        locator_ = std::move(locator);
    } else {
        BuildMarksAndLocator();
    }
    if (options.walk == SetWalk::kBricks) {
        bricks_ = std::move(bricks);
        chosenGrid_ = chosenGrid;
    }
}

void SetTracer::EnsureSlices() const {
    // Built once, whichever thread's ray needs them first; the others wait for it.
    std::call_once(slicesOnce_, [this] { const_cast<SetStructure&>(set_).BuildSlices(); });
}

std::vector<ExtentPiece> SetTracer::BuildMarksAndLocator() {
    // The new marking's pieces serve the brick walk; the slice walk's slices hold the whole
    // extents, so with it the Initial_List does too.
    const bool bricks = set_.Options().walk == SetWalk::kBricks;
    std::vector<ExtentPiece> pieces =
        ExtentPieces(set_, bricks && (set_.Options().marking & kMarkNew));
    marks_ = SetMarks(scene_, set_.Options().marking);
    locator_ = std::make_unique<ExtentLocator>(pieces, set_.Box());
    return pieces;
}

void SetTracer::Insert(const std::vector<uint32_t>& primIds) {
    set_.Insert(primIds);
    RebuildWalkIndexes();
}

BrickIndex SetTracer::BuildBricks(const std::vector<ExtentPiece>& pieces, BrickGrid grid) const {
    const SetOptions& o = set_.Options();
    const BrickSizing sizing = SizingFor(o, pieces.size(), grid);
    const uint64_t whole = BudgetBytes();
    if (whole > 0) {
        const size_t rest = set_.Bytes() + locator_->Bytes() + marks_.Bytes();
        const size_t budget = whole > rest ? size_t(whole - rest) : 0;
        return BuildBrickIndexWithin(pieces, set_.Box(), set_.Scale(), sizing, budget,
                                     o.buildThreads);
    }
    return BuildBrickIndex(pieces, set_.Box(), set_.Scale(), sizing, o.buildThreads);
}

void SetTracer::RebuildWalkIndexes(BrickGrid forcedGrid) {
    const std::vector<ExtentPiece> pieces = BuildMarksAndLocator();
    if (set_.Options().walk != SetWalk::kBricks) {
        if (set_.Options().repeatCheck == RepeatCheck::kUnmark) unmark_ = UnmarkIndex(set_);
        return;
    }
    const BrickGrid grid = forcedGrid != BrickGrid::kAuto ? forcedGrid : set_.Options().brickGrid;
    chosenGrid_ = grid == BrickGrid::kFine ? BrickGrid::kFine : BrickGrid::kCoarse;
    bricks_ = BuildBricks(pieces, chosenGrid_);
    // Above kAutoSamplePieces the fine grid is not tried: building both would double the
    // build of the scenes where it weighs most (--brick-grid fine still forces it).
    if (grid == BrickGrid::kAuto && !pieces.empty() && pieces.size() < kAutoSamplePieces) {
        // Both grids are exact; which is faster depends on how the scene's detail is spread,
        // so trace a sample through each and keep the fine grid only when the estimate says it
        // is clearly cheaper (the estimate counts steps and face reads, not the fine grid's
        // larger memory, which costs tetra some 5% at an equal count).
        const double coarseCost = SampleBrickCost(pieces);
        BrickIndex coarse = std::move(bricks_);
        bricks_ = BuildBricks(pieces, BrickGrid::kFine);
        if (PrefersFineGrid(coarseCost, SampleBrickCost(pieces))) {
            chosenGrid_ = BrickGrid::kFine;
        } else {
            bricks_ = std::move(coarse);
        }
    }
}

double SetTracer::SampleBrickCost(const std::vector<ExtentPiece>& pieces) const {
    // Rays from a sphere around the box toward random points of random extents (eye-ray
    // like), and from points inside random extents in random directions (secondary-ray like),
    // from a fixed seed so the choice is the same on every run and rank.
    uint64_t state = 0x2545F4914F6CDD1Dull;
    auto uniform = [&]() {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return double(state >> 11) * 0x1.0p-53;
    };
    auto inBox = [&](const Aabb& b) {
        return Vec3(b.lo.x + float(uniform()) * (b.hi.x - b.lo.x),
                    b.lo.y + float(uniform()) * (b.hi.y - b.lo.y),
                    b.lo.z + float(uniform()) * (b.hi.z - b.lo.z));
    };
    auto direction = [&]() {
        const double z = 2.0 * uniform() - 1.0, phi = 2.0 * M_PI * uniform();
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        return Vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    };
    const Aabb& box = set_.Box();
    const Vec3 centre = 0.5f * (box.lo + box.hi);
    const float radius = 1.5f * glm::length(box.hi - box.lo) + 1e-30f;
    TraceContext ctx(scene_.NumPrims());
    constexpr int kRays = 3072;
    for (int i = 0; i < kRays; ++i) {
        const Vec3 target = inBox(pieces[size_t(uniform() * double(pieces.size())) % pieces.size()].box);
        Ray ray;
        if (i % 3 == 2) {
            ray = Ray{target, direction(), Interval{0.0f, kInf}};
        } else {
            const Vec3 from = centre + radius * direction();
            ray = Ray{from, glm::normalize(target - from), Interval{0.0f, kInf}};
        }
        Intersect(ray, ctx);
    }
    // Nanoseconds a step and a face read cost on this machine, from the sweep in
    // docs/performance.md (balls and tree at both grids); the tests are the same for both.
    constexpr double kStepNs = 21.0, kReadNs = 2.6;
    return kStepNs * double(ctx.counters.steps) + kReadNs * double(ctx.counters.rejectedByFace);
}

uint64_t SetTracer::BudgetBytes() const {
    const SetOptions& o = set_.Options();
    if (o.budget == SetBudget::kBytes) return o.budgetBytes;
    const bool large = o.budget == SetBudget::kAuto && o.walk == SetWalk::kBricks &&
                       locator_ != nullptr && locator_->NumPieces() >= kLargeScenePieces;
    return large ? kAutoBytesPerPrim * scene_.NumPrims() : 0;
}

size_t SetTracer::Bytes() const {
    // Unmarking adds its occurrence index and one thread's scratch copy (each further thread
    // keeps another).
    const size_t unmark = unmark_.Empty() ? 0 : unmark_.Bytes() + unmark_.ScratchBytes();
    return set_.Bytes() + locator_->Bytes() + bricks_.Bytes() + marks_.Bytes() + unmark;
}

// Correctness (exactness against brute force). Let object O be hit at t_h in the ray's
// interval, and let s be the point where the walk starts (the later of the interval's start
// and the entry into the structure's box). The extent X of O is O's bounds with every face
// moved outward (kFaceRel), so a float hit point of O lies inside X. Either s lies in X (up to
// the point tolerance): then O is in the Initial_List, found by the locator and tested first.
// Or the ray enters X after s and before t_h: it then crosses the plane of one of X's faces at
// a point of that face, and that face is marked in the cells of the slice on that plane; the
// walk visits every slice crossing in order of t, looking up the cells within the point
// tolerance of the crossing point, so O is tested at that crossing. The walk stops only at a
// crossing beyond best.t (plus the tolerance): every object hit before best.t was entered
// before it, so nothing nearer is left. Ties at equal t go to the lower id (Closer).
template <bool kAnyHit>
void SetTracer::Trace(const Ray& ray, TraceContext& ctx, Hit& best) const {
    ++ctx.counters.rays;
    const bool unmark = !unmark_.Empty();
    // Unmarking (8.8): the ray's deletions are copied back from the originals on every way
    // out, so the thread's next ray starts from the original lists.
    struct RestoreAfterRay {
        const UnmarkIndex* index;
        TraceContext& ctx;
        ~RestoreAfterRay() {
            if (index) index->Restore(ctx);
        }
    } restore{unmark ? &unmark_ : nullptr, ctx};
    if (unmark) {
        unmark_.BeginRay(ctx);
    } else {
        ctx.NextRay();
    }
    SetRayFrame frame;
    if (!BeginSetRay(ray, set_.Box(), set_.Scale(), frame)) return;
    const Vec3 o = frame.o, d = frame.d;
    const float tStart = frame.tStart, tEnd = frame.tEnd;
    auto tolerance = [&](float t) { return frame.Tolerance(t); };

    // Tests object `id`, whose extent the ray is inside at tIn (entering or starting).
    auto test = [&](uint32_t id, float tIn) -> bool {
        if (unmark) {
            // Deleted from the ray's lists: the walk meets it no more (repeats are counted
            // where it meets a deleted entry).
            unmark_.Unmark(id, ctx);
        } else {
            if (ctx.mailbox[id] == ctx.stamp) {
                ++ctx.counters.avoided;
                return false;
            }
            ctx.mailbox[id] = ctx.stamp;
        }
        // A mark proves a miss for the whole ray (set/marks.cpp), so the mailbox (or the
        // deletion) keeps it.
        if (marks_.Any() && marks_.ProvesMiss(id, o, d, tIn, set_.Extents()[id], set_.Scale())) {
            ++ctx.counters.skippedByMarks;
            if (ctx.walkLog) Log(ctx.walkLog, "    %u: its marks prove a miss", id);
            return false;
        }
        ++ctx.counters.attempted;
        float t;
        if (IntersectPrimitive(scene_, id, ray, t)) {
            ++ctx.counters.testHits;
            if (ctx.walkLog) Log(ctx.walkLog, "    test %u: hit at t=%.9g", id, t);
            if (Closer(t, int32_t(id), best)) best = Hit{t, int32_t(id)};
            return true;
        }
        if (ctx.walkLog) Log(ctx.walkLog, "    test %u: miss", id);
        return false;
    };

    // The Initial_List: objects whose extent contains the starting point (none for a ray
    // that starts outside the box: BeginSetRay).
    const Vec3 s = o + tStart * d;
    const float tolS = tolerance(tStart);
    const bool startsOutside = frame.startsOutside;
    if (ctx.walkLog) {
        Log(ctx.walkLog, "ray from (%.9g, %.9g, %.9g) along (%.9g, %.9g, %.9g), box t in [%.9g, %.9g]",
            o.x, o.y, o.z, d.x, d.y, d.z, tStart, tEnd);
        if (startsOutside) {
            Log(ctx.walkLog, "  starts outside the box: no initial list");
        } else {
            Log(ctx.walkLog, "  initial list: extents containing (%.9g, %.9g, %.9g)", s.x, s.y,
                s.z);
        }
    }
    if (!startsOutside && unmark) {
        // The locator may name an object from several of its bins: without the mailbox the
        // Initial_List is gathered first, each object once (the order of the tests does not
        // change the nearest hit, ties going to the lower id).
        std::vector<uint32_t>& initial = ctx.initialList;
        initial.clear();
        locator_->ForEachContaining(s, tolS, [&](uint32_t id) { initial.push_back(id); });
        std::sort(initial.begin(), initial.end());
        initial.erase(std::unique(initial.begin(), initial.end()), initial.end());
        for (uint32_t id : initial) {
            if (test(id, tStart) && kAnyHit) return;
        }
    } else if (!startsOutside) {
        bool done = false;
        locator_->ForEachContaining(s, tolS, [&](uint32_t id) {
            if (done) return;
            if (test(id, tStart) && kAnyHit) done = true;
        });
        if (done) return;
    }

    const bool bricksUsable = bricks_.HasBoxes() &&
                              3.0f * tolerance(tEnd) <= bricks_.margin;  // see BrickIndex
    if (bricksUsable) {
        WalkBricks<kAnyHit>(frame, ctx, best, tStart, tEnd, test);
    } else {
        EnsureSlices();  // deferred slices (an atomic check once built)
        WalkSlices<kAnyHit>(ray, ctx, best, tStart, tEnd, test);
    }
}

template <bool kAnyHit, typename Test>
bool SetTracer::WalkSlices(const Ray& ray, TraceContext& ctx, const Hit& best, float tStart,
                           float tEnd, Test& test) const {
    const Vec3 o = ray.origin, d = ray.dir;
    const Vec3 inv = 1.0f / d;
    const float oMag = MaxAbs(o);
    auto tolerance = [&](float t) { return kPointRel * (oMag + std::abs(t) + set_.Scale()); };
    const Vec3 s = o + tStart * d;
    const float tolS = tolerance(tStart);
    // The first slice of each axis that the ray can still cross (5.5.1), taken a tolerance
    // early so a slice through the starting point is not skipped.
    uint32_t next[3];
    float tNext[3];
    for (int a = 0; a < 3; ++a) {
        const std::vector<float>& pos = set_.Positions(a);
        const uint32_t n = uint32_t(pos.size());
        tNext[a] = kInf;
        next[a] = UINT32_MAX;
        if (d[a] > 0.0f) {
            const uint32_t k = set_.Index(a).FirstAtOrAbove(pos, s[a] - tolS, ctx.counters.steps);
            if (k < n) {
                next[a] = k;
                tNext[a] = (pos[k] - o[a]) * inv[a];
            }
        } else if (d[a] < 0.0f) {
            uint32_t k = set_.Index(a).FirstAtOrAbove(pos, s[a] + tolS, ctx.counters.steps);
            while (k < n && pos[k] <= s[a] + tolS) ++k;
            if (k > 0) {
                next[a] = k - 1;
                tNext[a] = (pos[k - 1] - o[a]) * inv[a];
            }
        }
    }

    const float tEndSlack = tEnd + tolerance(tEnd);
    for (;;) {
        const int a = tNext[0] <= tNext[1] ? (tNext[0] <= tNext[2] ? 0 : 2)
                                            : (tNext[1] <= tNext[2] ? 1 : 2);
        const float t = tNext[a];
        if (!(t <= tEndSlack)) break;  // also ends when every axis is exhausted (inf)
        if (best.Valid() && t > best.t + tolerance(best.t)) break;
        ++ctx.counters.steps;

        const uint32_t k = next[a];
        const Slice& slice = set_.GetSlice(a, k);
        // With unmarking the ray reads its scratch copy of this slice's lists.
        const uint32_t* lists = unmark_.Empty() ? slice.ids.data()
                                                : ctx.unmarkLists.data() + unmark_.Base(a, k);
        const int u = AxisU(a), v = AxisV(a);
        const float pu = o[u] + t * d[u], pv = o[v] + t * d[v];
        const float e = tolerance(t);
        const CellGrid& g = slice.grid;
        if (ctx.walkLog) {
            Log(ctx.walkLog, "  slice %c[%u] at %c=%.9g, t=%.9g, point (%c=%.9g, %c=%.9g), %zu faces",
                kAxisName[a], k, kAxisName[a], slice.position, t, kAxisName[u], pu, kAxisName[v],
                pv, slice.entries.size());
        }
        if (!slice.ids.empty() && pu + e >= g.u0 && pv + e >= g.v0 &&
            pu - e <= g.u0 + float(g.nu) * g.du && pv - e <= g.v0 + float(g.nv) * g.dv) {
            uint32_t i0, i1, j0, j1;
            g.RangeU(pu - e, pu + e, i0, i1);
            g.RangeV(pv - e, pv + e, j0, j1);
            const bool multiCell = i0 != i1 || j0 != j1;
            for (uint32_t j = j0; j <= j1; ++j) {
                for (uint32_t i = i0; i <= i1; ++i) {
                    uint32_t begin, end;
                    slice.CellRange(i, j, begin, end, ctx.counters.cellLevels);
                    if (ctx.walkLog) {
                        Log(ctx.walkLog, "    cell (%u, %u) of %ux%u: %u objects", i, j, g.nu, g.nv,
                            end - begin);
                    }
                    for (uint32_t q = begin; q < end; ++q) {
                        if (lists[q] == UnmarkIndex::kDeleted) {
                            // Unmarked: tested earlier in this ray (what the mailbox avoids).
                            ++ctx.counters.avoided;
                            continue;
                        }
                        // The face itself, not just its cells: a crossing outside the face
                        // (beyond the tolerance) does not enter the extent there.
                        const SliceEntry& f = slice.entries[slice.entryOf[q]];
                        if (multiCell) {
                            // A face listed in several of the looked-up cells is met once:
                            // in the first of them (the reference-cell rule).
                            uint32_t fi0, fi1, fj0, fj1;
                            g.RangeU(f.u0, f.u1, fi0, fi1);
                            g.RangeV(f.v0, f.v1, fj0, fj1);
                            if (i != std::max(i0, fi0) || j != std::max(j0, fj0)) continue;
                        }
                        if (pu + e < f.u0 || pu - e > f.u1 || pv + e < f.v0 || pv - e > f.v1) {
                            ++ctx.counters.rejectedByFace;
                            if (ctx.walkLog) {
                                Log(ctx.walkLog, "    %u: the crossing misses its face", f.primId);
                            }
                            continue;
                        }
                        if (ctx.walkLog && (f.marks & kEntryCentral)) {
                            Log(ctx.walkLog, "    %u: its central slice (the mark is consulted)",
                                f.primId);
                        }
                        if (test(lists[q], t) && kAnyHit) return true;
                    }
                }
            }
        }
        // Blank-volume bypass (5.5.3): entering a box no extent reaches into, jump to where
        // the ray leaves it. Only when the crossing point is inside the face by more than the
        // tolerance, so the skipped part of the ray is surely inside the box.
        const CellGrid& bg = slice.blankGrid;
        const bool up = d[a] > 0.0f;
        const std::vector<uint32_t>& blankStart = up ? slice.blankStart : slice.blankStartDown;
        const std::vector<uint32_t>& blankIds = up ? slice.blankIds : slice.blankIdsDown;
        if (!blankStart.empty() && pu > bg.u0 && pv > bg.v0 &&
            pu < bg.u0 + float(bg.nu) * bg.du && pv < bg.v0 + float(bg.nv) * bg.dv) {
            uint32_t i0, i1, j0, j1;
            bg.RangeU(pu, pu, i0, i1);
            bg.RangeV(pv, pv, j0, j1);
            const size_t c = size_t(j0) * bg.nu + i0;
            bool jumped = false;
            for (uint32_t q = blankStart[c]; q < blankStart[c + 1] && !jumped; ++q) {
                const BlankBox& b = set_.BlankBoxes()[blankIds[q]];
                const std::vector<float>& posU = set_.Positions(u);
                const std::vector<float>& posV = set_.Positions(v);
                if (!(pu > posU[b.lo[u]] + e && pu < posU[b.hi[u]] - e &&
                      pv > posV[b.lo[v]] + e && pv < posV[b.hi[v]] - e)) {
                    continue;
                }
                // Where the ray leaves the box: the nearest far face.
                float tExit = kInf;
                for (int x = 0; x < 3; ++x) {
                    if (d[x] == 0.0f) continue;
                    const float face = set_.Positions(x)[d[x] > 0.0f ? b.hi[x] : b.lo[x]];
                    tExit = std::min(tExit, (face - o[x]) * inv[x]);
                }
                if (!(tExit > t)) continue;  // nothing to skip
                ++ctx.counters.blankJumps;
                if (ctx.walkLog) {
                    Log(ctx.walkLog, "    blank box %u entered: jump to t=%.9g", blankIds[q],
                        tExit);
                }
                // Every axis resumes at its first slice inside the box range whose crossing
                // is not before the exit (less the tolerance): the skipped crossings all lie
                // inside the box.
                const float tResume = tExit - tolerance(tExit);
                for (int x = 0; x < 3; ++x) {
                    if (d[x] == 0.0f) continue;
                    const std::vector<float>& pos = set_.Positions(x);
                    uint32_t lo = b.lo[x], hi = b.hi[x];
                    // The entry slice itself has been crossed: never resume on it.
                    if (x == a) {
                        if (d[x] > 0.0f) lo = k + 1; else hi = k - 1;
                    }
                    if (d[x] > 0.0f) {
                        // smallest k in [lo, hi] with t(k) >= tResume
                        while (lo < hi) {
                            const uint32_t m = lo + (hi - lo) / 2;
                            if ((pos[m] - o[x]) * inv[x] >= tResume) hi = m; else lo = m + 1;
                        }
                        if (lo > next[x] || x == a) {
                            next[x] = lo;
                            tNext[x] = (pos[lo] - o[x]) * inv[x];
                        }
                    } else {
                        // largest k in [lo, hi] with t(k) >= tResume
                        while (lo < hi) {
                            const uint32_t m = lo + (hi - lo + 1) / 2;
                            if ((pos[m] - o[x]) * inv[x] >= tResume) lo = m; else hi = m - 1;
                        }
                        if (lo < next[x] || x == a) {
                            next[x] = lo;
                            tNext[x] = (pos[lo] - o[x]) * inv[x];
                        }
                    }
                }
                jumped = true;
            }
            if (jumped) continue;
        }
        // Column skip: inside one column of the axis's column index (with the tolerance to
        // spare), the next slice with anything in this column is the next one listed there.
        // While the ray stays in the column shrunk by the tolerance, each crossing between
        // would look up only what lies in this column, which is nothing: skip them. The ray's
        // points between here and tLeave lie in the shrunk column (it is convex).
        const ColumnIndex& ci = set_.Columns(a);
        const CellGrid& cg = ci.grid;
        if (!ci.start.empty() && pu - e >= cg.u0 && pv - e >= cg.v0 &&
            pu + e < cg.u0 + float(cg.nu) * cg.du && pv + e < cg.v0 + float(cg.nv) * cg.dv) {
            uint32_t i0, i1, j0, j1;
            cg.RangeU(pu - e, pu + e, i0, i1);
            cg.RangeV(pv - e, pv + e, j0, j1);
            if (i0 == i1 && j0 == j1) {
                const size_t c = size_t(j0) * cg.nu + i0;
                const uint32_t* first = ci.slices.data() + ci.start[c];
                const uint32_t* last = ci.slices.data() + ci.start[c + 1];
                const std::vector<float>& pos = set_.Positions(a);
                const int64_t n = int64_t(pos.size());
                // The next listed slice in the ray's direction (n or -1 when none).
                int64_t kn;
                if (d[a] > 0.0f) {
                    const uint32_t* it = std::upper_bound(first, last, k);
                    kn = it == last ? n : int64_t(*it);
                } else {
                    const uint32_t* it = std::lower_bound(first, last, k);
                    kn = it == first ? -1 : int64_t(*(it - 1));
                }
                const int64_t dir = d[a] > 0.0f ? 1 : -1;
                const int64_t skippable = (kn - int64_t(k)) * dir - 1;  // slices strictly between
                if (skippable > 0) {
                    const float cu0 = cg.u0 + float(i0) * cg.du + e;
                    const float cu1 = cg.u0 + float(i0 + 1) * cg.du - e;
                    const float cv0 = cg.v0 + float(j0) * cg.dv + e;
                    const float cv1 = cg.v0 + float(j0 + 1) * cg.dv - e;
                    float tLeave = kInf;
                    if (d[u] != 0.0f) {
                        tLeave = std::min(tLeave, ((d[u] > 0.0f ? cu1 : cu0) - o[u]) * inv[u]);
                    }
                    if (d[v] != 0.0f) {
                        tLeave = std::min(tLeave, ((d[v] > 0.0f ? cv1 : cv0) - o[v]) * inv[v]);
                    }
                    // The furthest of the skippable slices crossed before tLeave.
                    auto tOf = [&](int64_t m) {
                        return (pos[size_t(int64_t(k) + dir * m)] - o[a]) * inv[a];
                    };
                    int64_t lo = 0, hi = skippable;
                    while (lo < hi) {
                        const int64_t m = lo + (hi - lo + 1) / 2;
                        if (tOf(m) <= tLeave) lo = m; else hi = m - 1;
                    }
                    if (lo > 0) {
                        const int64_t target = int64_t(k) + dir * (lo + 1);
                        ctx.counters.skippedSlices += uint64_t(lo);
                        if (ctx.walkLog) {
                            Log(ctx.walkLog, "    column (%u, %u) empty for the next %lld %c slices",
                                i0, j0, (long long)lo, kAxisName[a]);
                        }
                        if (target >= 0 && target < n) {
                            next[a] = uint32_t(target);
                            tNext[a] = (pos[size_t(target)] - o[a]) * inv[a];
                        } else {
                            tNext[a] = kInf;
                        }
                        continue;
                    }
                }
            }
        }
        // Advance this axis to its next slice in the ray's direction.
        const std::vector<float>& pos = set_.Positions(a);
        if (d[a] > 0.0f) {
            if (k + 1 < pos.size()) {
                next[a] = k + 1;
                tNext[a] = (pos[k + 1] - o[a]) * inv[a];
            } else {
                tNext[a] = kInf;
            }
        } else {
            if (k > 0) {
                next[a] = k - 1;
                tNext[a] = (pos[k - 1] - o[a]) * inv[a];
            } else {
                tNext[a] = kInf;
            }
        }
    }
    return false;
}

// The brick walk (set/brick_walk.h, where its correctness is argued), testing each object whose
// extent face the ray crosses as soon as it is read.
template <bool kAnyHit, typename Test>
bool SetTracer::WalkBricks(const SetRayFrame& frame, TraceContext& ctx, const Hit& best,
                           float tStart, float tEnd, Test& test) const {
    const float tEndSlack = tEnd + frame.Tolerance(tEnd);
    const float limit =
        best.Valid() ? std::min(tEndSlack, best.t + frame.Tolerance(best.t)) : tEndSlack;
    auto visit = [&](uint32_t id, float t, int, float, float& lim) {
        if (!test(id, t)) return false;
        if (kAnyHit) return true;
        lim = std::min(tEndSlack, best.t + frame.Tolerance(best.t));
        return false;
    };
    return WalkBrickIndex(bricks_, frame, tStart, limit, visit, ctx.counters.steps,
                          ctx.counters.rejectedByFace, ctx.walkLog);
}

Hit SetTracer::Intersect(const Ray& ray, TraceContext& ctx) const {
    Hit best;
    Trace<false>(ray, ctx, best);
    if (ctx.walkLog) {
        if (best.Valid()) {
            Log(ctx.walkLog, "nearest hit: primitive %d at t=%.9g", best.primId, best.t);
        } else {
            Log(ctx.walkLog, "no hit");
        }
    }
    return best;
}

bool SetTracer::Occluded(const Ray& ray, TraceContext& ctx) const {
    Hit best;
    Trace<true>(ray, ctx, best);
    return best.Valid();
}

// For the packets' rays that walk alone (set/packets/tracer_packets.cpp).
template void SetTracer::Trace<false>(const Ray&, TraceContext&, Hit&) const;
template void SetTracer::Trace<true>(const Ray&, TraceContext&, Hit&) const;

}  // namespace setmpi
