#include "dist/remote_walk.h"

#include <algorithm>

#include "common/geometry/primitives.h"

namespace setmpi {

PuSetView::PuSetView(const Scene& scene_, const Aabb& box_, float scale_,
                     const std::vector<float> positions_[3], std::vector<ExtentPiece> pieces,
                     std::vector<Aabb> extents_, uint8_t marking, SliceStorage storage_)
    : scene(scene_),
      box(box_),
      scale(scale_),
      margin(kBrickMarginRel * scale_),
      extents(std::move(extents_)),
      storage(storage_),
      locator(std::move(pieces), box_),
      marks(scene_, marking) {
    for (int a = 0; a < 3; ++a) {
        positions[a] = positions_[a];
        index[a].Build(positions[a], box.lo[a], box.hi[a], size_t(1) << 20);
    }
    const std::vector<size_t> held = storage.SlicesPerAu();
    for (size_t u = 0; u < held.size(); ++u) {
        if (held[u] == 0) continue;
        soleUnit = soleUnit == -1 ? int(u) : -2;
    }
    if (soleUnit < 0) soleUnit = -1;
}

float RemoteWalk::Limit() const {
    return best_.Valid() ? std::min(tEndSlack_, best_.t + frame_.Tolerance(best_.t)) : tEndSlack_;
}

bool RemoteWalk::Test(uint32_t id, float tIn, TraceCounters& counters) {
    const auto at = std::lower_bound(tested_.begin(), tested_.end(), id);
    if (at != tested_.end() && *at == id) {
        ++counters.avoided;
        return false;
    }
    tested_.insert(at, id);
    const PuSetView& v = *view_;
    // A mark proves a miss for the whole ray (set/marks.cpp), so the mailbox keeps it.
    if (v.marks.Any() && v.marks.ProvesMiss(id, frame_.o, frame_.d, tIn, v.extents[id], v.scale)) {
        ++counters.skippedByMarks;
        return false;
    }
    ++counters.attempted;
    float t;
    if (!IntersectPrimitive(v.scene, id, ray_, t)) return false;
    ++counters.testHits;
    if (Closer(t, int32_t(id), best_)) best_ = Hit{t, int32_t(id)};
    return true;
}

bool RemoteWalk::Begin(const PuSetView& view, const Ray& ray, bool anyHit,
                       TraceCounters& counters) {
    view_ = &view;
    ray_ = ray;
    anyHit_ = anyHit;
    best_ = Hit{};
    tested_.clear();
    cands_.clear();
    units_.clear();
    ++counters.rays;
    if (!BeginSetRay(ray, view.box, view.scale, frame_)) return done_ = true;
    tEndSlack_ = frame_.tEnd + frame_.Tolerance(frame_.tEnd);
    if (!frame_.startsOutside) {
        // The Initial_List, as SetTracer::Trace takes it.
        const Vec3 s = frame_.o + frame_.tStart * frame_.d;
        bool stop = false;
        view.locator.ForEachContaining(s, frame_.Tolerance(frame_.tStart), [&](uint32_t id) {
            if (!stop && Test(id, frame_.tStart, counters) && anyHit_) stop = true;
        });
        if (stop) return done_ = true;
    }
    bricks_ = BricksUsable(frame_, view.margin);
    ta_ = frame_.tStart;
    // With a hit already in hand one window reaches it; else a first share of the path.
    tb_ = best_.Valid() ? Limit()
                        : std::min(tEndSlack_, ta_ + view.firstWindow * (frame_.tEnd - frame_.tStart));
    return done_ = FindUnits(counters);
}

bool RemoteWalk::FindUnits(TraceCounters& counters) {
    const PuSetView& v = *view_;
    const SliceStorage& storage = v.storage;
    units_.clear();
    if (v.soleUnit >= 0) {
        // The lookups below would name it for every window that moves along an axis with
        // slices (they always name the slice nearest the window's range), so no lookup.
        for (int a = 0; a < 3; ++a) {
            if (frame_.d[a] != 0.0f && !v.positions[a].empty()) {
                units_.push_back(v.soleUnit);
                return false;
            }
        }
    } else {
        // The slices the window's faces can lie on, per axis: those between the positions
        // the ray passes over from a tolerance before ta to tb (and a little more).
        const float tFrom = ta_ - frame_.Tolerance(ta_);
        const float slack = 2.0f * frame_.Tolerance(std::max(std::abs(tFrom), std::abs(tb_)));
        for (int a = 0; a < 3; ++a) {
            if (frame_.d[a] == 0.0f || v.positions[a].empty()) continue;
            const float p0 = frame_.o[a] + tFrom * frame_.d[a], p1 = frame_.o[a] + tb_ * frame_.d[a];
            const std::vector<float>& pos = v.positions[a];
            const size_t last = pos.size() - 1;
            uint64_t unused = 0;
            const size_t i0 = std::min<size_t>(last, v.index[a].FirstAtOrAbove(pos, std::min(p0, p1) - slack, unused));
            const size_t i1 = std::min<size_t>(last, v.index[a].FirstAtOrAbove(pos, std::max(p0, p1) + slack, unused));
            storage.ForEachAu(storage.Global(a, uint32_t(i0)), storage.Global(a, uint32_t(i1)),
                              [&](int au) { units_.push_back(au); });
        }
        std::sort(units_.begin(), units_.end());
        units_.erase(std::unique(units_.begin(), units_.end()), units_.end());
    }
    if (!units_.empty()) return false;
    // No unit holds a slice this window crosses: nothing to test in it; on to the next.
    return Advance(counters);
}

bool RemoteWalk::Advance(TraceCounters& counters) {
    std::sort(cands_.begin(), cands_.end(), [](const Candidate& p, const Candidate& q) {
        return p.t != q.t ? p.t < q.t : p.primId < q.primId;
    });
    float limit = Limit();
    for (const Candidate& c : cands_) {
        if (c.t > limit) break;
        if (Test(c.primId, c.t, counters)) {
            if (anyHit_) {
                cands_.clear();
                return done_ = true;
            }
            limit = Limit();
        }
    }
    cands_.clear();
    return NextWindow(counters);
}

bool RemoteWalk::NextWindow(TraceCounters& counters) {
    const float limit = Limit();
    // Every face crossed up to tb has been read: a walk that reached the limit is over.
    if (tb_ >= limit) return done_ = true;
    const float width = tb_ - ta_;
    ta_ = tb_;
    tb_ = std::min(limit, tb_ + std::max(2.0f * width, frame_.Tolerance(tb_)));
    return done_ = FindUnits(counters);
}

namespace {
bool ByTThenId(const Candidate& p, const Candidate& q) {
    return p.t != q.t ? p.t < q.t : p.primId < q.primId;
}
}  // namespace

size_t RemoteWalk::Gather() {
    gathered_.clear();
    gatheredRepeats_ = 0;
    const float limit = Limit();
    for (const Candidate& c : cands_) {
        if (c.t > limit) continue;
        if (std::binary_search(tested_.begin(), tested_.end(), c.primId)) {
            ++gatheredRepeats_;
            continue;
        }
        gathered_.push_back(c);
    }
    // Each object once, at its first entry: by id (then t), the first of each id, back in
    // order of t.
    std::sort(gathered_.begin(), gathered_.end(), [](const Candidate& p, const Candidate& q) {
        return p.primId != q.primId ? p.primId < q.primId : p.t < q.t;
    });
    const auto last = std::unique(gathered_.begin(), gathered_.end(),
                                  [](const Candidate& p, const Candidate& q) { return p.primId == q.primId; });
    gatheredRepeats_ += uint64_t(gathered_.end() - last);
    gathered_.erase(last, gathered_.end());
    std::sort(gathered_.begin(), gathered_.end(), ByTThenId);
    return gathered_.size();
}

void RemoteWalk::Share(size_t r, size_t shares, std::vector<Candidate>& out) const {
    out.clear();
    for (size_t i = r; i < gathered_.size(); i += shares) out.push_back(gathered_[i]);
}

bool RemoteWalk::AdvanceWith(const Hit& found, TraceCounters& counters) {
    // Every gathered object has been decided (tested or proved a miss by its marks); the
    // repeats left out are what the mailbox avoided.
    counters.avoided += gatheredRepeats_;
    for (const Candidate& c : gathered_) tested_.push_back(c.primId);
    std::sort(tested_.begin(), tested_.end());
    gathered_.clear();
    cands_.clear();
    if (found.Valid() && Closer(found.t, found.primId, best_)) best_ = found;
    if (anyHit_ && best_.Valid()) return done_ = true;
    return NextWindow(counters);
}

Hit RemoteWalk::TestShare(const PuSetView& v, const Ray& ray, bool anyHit, const Candidate* c,
                          size_t n, TraceCounters& counters) {
    Hit best;
    SetRayFrame frame;
    // The asking PU's frame for the same ray: the same origin, direction and tolerances.
    if (!BeginSetRay(ray, v.box, v.scale, frame)) return best;
    const float tEndSlack = frame.tEnd + frame.Tolerance(frame.tEnd);
    for (size_t i = 0; i < n; ++i) {
        const float limit = best.Valid() ? std::min(tEndSlack, best.t + frame.Tolerance(best.t)) : tEndSlack;
        if (c[i].t > limit) break;
        const uint32_t id = c[i].primId;
        if (v.marks.Any() && v.marks.ProvesMiss(id, frame.o, frame.d, c[i].t, v.extents[id], v.scale)) {
            ++counters.skippedByMarks;
            continue;
        }
        ++counters.attempted;
        float t;
        if (!IntersectPrimitive(v.scene, id, ray, t)) continue;
        ++counters.testHits;
        if (Closer(t, int32_t(id), best)) best = Hit{t, int32_t(id)};
        if (anyHit) break;
    }
    return best;
}

Hit TraceWithStores(const PuSetView& view, const std::vector<const FaceSource*>& stores,
                    const Ray& ray, bool anyHit, TraceCounters& counters, size_t shares) {
    RemoteWalk walk;
    if (walk.Begin(view, ray, anyHit, counters)) return walk.Result();
    std::vector<Candidate> list;
    AuCounters au;
    for (;;) {
        for (int unit : walk.Units()) {
            list.clear();
            stores[size_t(unit)]->Collect(walk.Frame(), walk.WindowStart(), walk.WindowEnd(),
                                         walk.Bricks(), list, au);
            walk.Add(list.data(), list.size());
        }
        if (shares == 0) {
            if (walk.Advance(counters)) break;
            continue;
        }
        // As --intersect-tree's group: the shares tested apart, their hits reduced.
        walk.Gather();
        Hit best;
        std::vector<Candidate> share;
        for (size_t r = 0; r < shares; ++r) {
            walk.Share(r, shares, share);
            const Hit h = RemoteWalk::TestShare(view, ray, anyHit, share.data(), share.size(), counters);
            if (h.Valid() && Closer(h.t, h.primId, best)) best = h;
        }
        if (walk.AdvanceWith(best, counters)) break;
    }
    counters.steps += au.steps;
    counters.rejectedByFace += au.rejected;
    return walk.Result();
}

}  // namespace setmpi
