// SET's traversal on a processor unit whose slices are held by auxiliary units (dissertation
// 8.3.3 and PARALLEL_SET step 2): a resumable state machine per ray. It tests the
// Initial_List itself (the PU finds a new ray's initial slices itself, 8.3.3 step 4), then
// walks the ray in windows of t: for each window it names the units whose slices the window
// crosses, waits for their object lists (the objects whose extent face the ray crosses in
// the window, AuStore::Collect), tests them in order of t, and either stops (the nearest hit
// lies within the window: nothing entered later can be nearer) or moves to the next, twice
// as long. While it waits the PU traces other rays.
//
// Exactness follows SetTracer::Trace's argument: the windows tile [tStart, limit] (each
// reading a tolerance before its start), every face crossed in a window is reported by the
// unit holding its slice, and a walk ends only once the windows reach past the nearest hit
// plus the tolerance. The result is the nearest hit, ties to the lower id, whatever order
// the units answer in: the same hit as the single-process walk.
#pragma once

#include <memory>
#include <vector>

#include "common/accel/accel.h"
#include "common/set/extent_locator.h"
#include "common/geometry/scene.h"
#include "common/set/extent_pieces.h"
#include "common/set/marks.h"
#include "common/set/ray_frame.h"
#include "common/set/structure.h"
#include "dist/face_query.h"
#include "dist/slice_storage.h"

namespace setmpi {

// What a processor unit knows of the SET structure: the scene (the array V), the extents
// (for the Initial_List and the marks), the slice positions and which unit holds which slice.
struct PuSetView {
    PuSetView(const Scene& scene, const Aabb& box, float scale, const std::vector<float> positions[3],
              std::vector<ExtentPiece> pieces, std::vector<Aabb> extents, uint8_t marking,
              SliceStorage storage);
    const Scene& scene;
    Aabb box;
    float scale = 1, margin = 0;
    std::vector<float> positions[3];
    SliceIndex index[3];        // constant-time slice lookup (5.5.1) over the positions
    std::vector<Aabb> extents;  // by primitive id
    SliceStorage storage;
    ExtentLocator locator;
    SetMarks marks;
    // The first window as a share of the ray's path through the box; later ones double.
    float firstWindow = 0.5f;
    // Per unit, the box its faces reach (AuStore::FaceBox), when known: a window that misses
    // a unit's box does not ask it.
    std::vector<Aabb> unitBoxes;
    // The unit holding every slice when one does (one AU, or all others empty), else -1:
    // each window then asks it without looking its slices up.
    int soleUnit = -1;
};

class RemoteWalk {
public:
    // Starts a walk. Returns true when it is already over: the ray misses the box, the
    // Initial_List answered an any-hit query, or nothing is left to ask for.
    bool Begin(const PuSetView& view, const Ray& ray, bool anyHit, TraceCounters& counters);
    // The window to ask for, the units to ask (distinct, ascending) and the ray's frame.
    float WindowStart() const { return ta_; }
    float WindowEnd() const { return tb_; }
    bool Bricks() const { return bricks_; }
    const SetRayFrame& Frame() const { return frame_; }
    const Ray& GetRay() const { return ray_; }
    bool AnyHit() const { return anyHit_; }
    const std::vector<int>& Units() const { return units_; }
    // One unit's answer for the current window.
    void Add(const Candidate* candidates, size_t n) { cands_.insert(cands_.end(), candidates, candidates + n); }
    // Every unit asked has answered: tests what they sent. True when the walk is over, else
    // the next window is set (with its units).
    bool Advance(TraceCounters& counters);
    // The nearest hit (any hit for an any-hit query), invalid for a miss.
    const Hit& Result() const { return best_; }

    // --intersect-tree (dissertation 8.6), in place of Advance: once every unit asked has
    // answered, Gather takes the candidates Advance would consider (entered within the limit
    // as it stands, not tested before in this ray, each object once, at its first entry) in
    // order of t and returns how many; they are tested elsewhere (TestShare, in shares), and
    // AdvanceWith goes on from their nearest hit (any hit; invalid if none), as Advance would.
    // The same hit as Advance: Advance stops at candidates entered beyond the nearest hit
    // found, which cannot hold a nearer one (an object is hit inside its extent, so after the
    // ray enters it); testing them too changes the tests made, not the hit.
    size_t Gather();
    const std::vector<Candidate>& Gathered() const { return gathered_; }
    // Share r of `shares` of the gathered candidates: every shares-th one from the r-th, so
    // each share runs from near to far and stops early where the whole list would.
    void Share(size_t r, size_t shares, std::vector<Candidate>& out) const;
    bool AdvanceWith(const Hit& found, TraceCounters& counters);
    // The gathered candidates tested here, one after another (the same tests as Advance),
    // then on as AdvanceWith: for a window gathered and not handed out.
    bool AdvanceGathered(TraceCounters& counters) {
        return AdvanceWith(TestShare(*view_, ray_, anyHit_, gathered_.data(), gathered_.size(), counters),
                           counters);
    }
    // Tests candidates of `ray` (distinct, in order of t) as Advance does, without a
    // mailbox: their nearest hit (the first hit with anyHit), stopping at candidates entered
    // beyond the nearest found.
    static Hit TestShare(const PuSetView& view, const Ray& ray, bool anyHit,
                         const Candidate* candidates, size_t n, TraceCounters& counters);

private:
    bool Test(uint32_t id, float tIn, TraceCounters& counters);
    // After a window's candidates are tested: the next window, or the end of the walk.
    bool NextWindow(TraceCounters& counters);
    float Limit() const;
    // Sets units_ for the current window; moves on past windows no unit holds slices of.
    // True when the walk is over.
    bool FindUnits(TraceCounters& counters);

    const PuSetView* view_ = nullptr;
    Ray ray_;
    SetRayFrame frame_;
    bool anyHit_ = false, bricks_ = true, done_ = false;
    float ta_ = 0, tb_ = 0, tEndSlack_ = 0;
    Hit best_;
    std::vector<int> units_;
    std::vector<Candidate> cands_;
    std::vector<Candidate> gathered_;  // --intersect-tree: the window's tests to hand out
    uint64_t gatheredRepeats_ = 0;     // and the repeats left out of them
    std::vector<uint32_t> tested_;  // the mailbox (5.5.2) of this ray: ids tested, ascending
};

// Traces a ray through units held in this process (tests, and a rank that is both PU and
// AU): the reference the message-passing walk must equal. With `shares`, each window's
// candidates are tested as --intersect-tree's group tests them: gathered, every shares-th one
// tested apart, the hits reduced.
Hit TraceWithStores(const PuSetView& view, const std::vector<const FaceSource*>& stores,
                    const Ray& ray, bool anyHit, TraceCounters& counters, size_t shares = 0);

}  // namespace setmpi
