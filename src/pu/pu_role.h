// A processor unit (dissertation 8.3.3): start rays arrive from the host into its input
// queue; each is traced as an intensity tree on a fiber of its own (the Whitted recursion of
// render/shade.cpp, unchanged), whose rays walk the SET slices window by window
// (RemoteWalk), asking the AUs that hold the slices for object lists. A ray waiting for
// lists sits in the wait queue while the other trees go on; requests for the same AU are
// packed into one message. Finished trees go back to the host as final intensities.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <vector>

#include "common/accel/accel.h"
#include "pu/cell_cache.h"
#include "pu/fiber.h"
#include "dist/dist_settings.h"
#include "dist/face_query.h"
#include "dist/rank_layout.h"
#include "common/render/render.h"
#include "dist/router.h"
#include "dist/remote_walk.h"

namespace setmpi {

// What one PU counted (reduced to the host at the end as plain data; a field is reported by
// its row in kRankStats, app/rank_totals.cpp).
struct PuCounters {
    uint64_t startRays = 0;       // trees traced
    uint64_t requests = 0;        // <ray, window> requests sent to AUs
    uint64_t localRequests = 0;   // answered by this rank's own AU, without a message
    uint64_t requestMessages = 0;
    uint64_t windows = 0;         // rounds of waiting
    uint64_t inputQueueMax = 0, waitQueueMax = 0;
    double inputQueueSum = 0, waitQueueSum = 0;  // sampled once a step
    uint64_t samples = 0;
    uint64_t boxRequests = 0, cacheHits = 0, cacheMisses = 0;  // --cache-cells
    uint64_t cacheEvictions = 0, cachePeakBytes = 0;           // and --node-memory
    uint64_t keptBytes = 0;  // the structure it holds whole (the cached scheme's bricks)
    // --intersect-tree: windows whose candidates this PU handed to its group, the candidates
    // in them, and the shares it tested for other PUs with the tests they took.
    uint64_t treeJobs = 0, treeCandidates = 0, treeShares = 0, treeTests = 0;
};

class PuRole {
public:
    PuRole(Router& router, const RankLayout& layout, const RoleSettings& options,
           const Scene& scene, const FrameSpec& frame, const PuSetView& view,
           const FaceSource* localStore);
    ~PuRole();

    void OnWork(const std::vector<char>& message);
    void OnReply(const std::vector<char>& message);
    void OnBoxReply(const std::vector<char>& message);
    // --intersect-tree: a share of another PU's candidates to test, and a subtree's nearest hit.
    void OnTestJob(const std::vector<char>& message);
    void OnTestResult(const std::vector<char>& message);
    // --cache-cells: the layout of every AU's bricks, which a PU with a cache walks itself.
    void SetUnitLayouts(std::vector<UnitLayout> layouts) { layouts_ = std::move(layouts); }
    // Starts and runs trees until all wait, sends the packed requests and the results.
    // Returns whether it did anything.
    bool Step();
    // Waiting for object lists (the watchdog names these AUs), or for work.
    bool WaitingForLists() const { return waitingTrees_ > 0; }
    std::vector<int> AusOwing() const;
    const RenderStats& Stats() const { return stats_; }
    const PuCounters& Counters() const { return counters_; }

    // The ray queries of the trees, on the running fiber (PuAccelerator): one, or the
    // any-hit queries of several rays walked together (the shadow rays of one hit point).
    Hit Walk(const Ray& ray, bool anyHit, TraceContext& ctx);
    void WalkAnyHits(const Ray* rays, size_t n, TraceContext& ctx, bool* occluded);

private:
    struct Tree;
    void StartTree(uint32_t k);
    // Sends (or, merged, answers here) walk's request for its window to AU number `unit`.
    void AskUnit(Tree& tree, RemoteWalk& walk, uint32_t ticket, int unit,
                 std::vector<Candidate>& local, AuCounters& localCounters);
    // --cache-cells with the AUs' layouts in hand: the PU walks the AUs' boxes itself.
    bool Caching() const {
        return (options_.dist.cacheCells > 0 || options_.dist.cacheBytes > 0) && !layouts_.empty();
    }
    // Suspends the running tree until every list it asked for is in.
    void WaitForLists(Tree& tree);
    // --intersect-tree: gathers the walk's window and says whether it goes to the group
    // (else AdvanceGathered tests it here); handing it out: a share to every other PU of the
    // subcube, this PU's own tested here; the group's children then owe their subtrees' hits
    // (tree.pending).
    bool ShareWindow(RemoteWalk& walk) const;
    void ShareTests(Tree& tree, RemoteWalk& walk, uint32_t ticket, TraceCounters& counters);
    // A member's part of a job: its share's hit merged with its children's, sent up to its
    // parent once all are in.
    struct MemberJob {
        Hit best;
        int childrenLeft = 0;
        bool tested = false;
    };
    MemberJob& Member(int root, uint32_t ticket);
    void SendUpIfDone(int root, uint32_t ticket);
    // One request of tree `t` (ticket) answered by AU number `au`.
    void Answered(Tree& t, uint32_t ticket, int au);
    void FinishTree(Tree& tree);
    void FlushRequests(bool all);
    void FlushResults(bool all);
    void AskForWork();

    Router& router_;
    const RankLayout& layout_;
    const RoleSettings options_;
    FrameSpec frame_;
    const PuSetView& view_;
    const FaceSource* localStore_;  // this rank's own AU's store (merged roles)
    int localAu_ = -1;
    std::unique_ptr<Accelerator> accel_;
    std::unique_ptr<Renderer> renderer_;
    FrameBuffers buffers_;
    RenderStats stats_;
    PuCounters counters_;

    std::vector<std::unique_ptr<Tree>> trees_;  // one per start ray in flight
    std::vector<uint32_t> freeTrees_;
    std::deque<uint32_t> input_;    // start rays (grid points) not begun
    std::vector<uint32_t> ready_;   // trees whose lists are all in
    size_t waitingTrees_ = 0;
    uint32_t running_ = 0;          // the tree on the running fiber
    std::vector<std::vector<ListRequest>> outbox_;  // per AU number
    std::vector<std::vector<BoxRequest>> boxOutbox_;  // per AU number (--cache-cells)
    std::vector<UnitLayout> layouts_;
    CellCache cache_;
    std::vector<uint32_t> owed_;    // per AU number: requests not answered yet
    std::vector<PointResult> results_;
    bool askedForWork_ = false;
    bool noMoreWork_ = false;
    int treeBits_ = 0;  // --intersect-tree: the dimension of this PU's group (0: off)
    std::map<std::pair<int, uint32_t>, MemberJob> memberJobs_;  // by (root, ticket)
};

}  // namespace setmpi
