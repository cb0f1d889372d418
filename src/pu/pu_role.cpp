#include "pu/pu_role.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace setmpi {
namespace {

// The accelerator the renderer sees on a PU: every query becomes a remote walk on the
// running fiber.
class PuAccelerator : public Accelerator {
public:
    explicit PuAccelerator(PuRole& pu) : pu_(pu) {}
    std::string Name() const override { return "set (distributed)"; }
    Hit Intersect(const Ray& ray, TraceContext& ctx) const override { return pu_.Walk(ray, false, ctx); }
    bool Occluded(const Ray& ray, TraceContext& ctx) const override {
        return pu_.Walk(ray, true, ctx).Valid();
    }
    void OccludedMany(const Ray* rays, size_t n, TraceContext& ctx, bool* occluded) const override {
        pu_.WalkAnyHits(rays, n, ctx, occluded);
    }
    size_t Bytes() const override { return 0; }

private:
    PuRole& pu_;
};

// What a PU fetches ahead of resuming a tree: the start of the tree's state, and the start
// of its fiber's saved frames (a suspended tree's frames take about 2 KB on average, at most
// 6.5 KB).
constexpr size_t kTreePrefetchBytes = 512, kFramesPrefetchBytes = 2048;

// Results go back in messages of this many start rays (or fewer when the PU runs dry).
constexpr size_t kResultsPerMessage = 64;

// A request's ticket names the tree (its slot) and which of the tree's walks asked (a tree
// walks the shadow rays of one hit point together, WalkAnyHits).
constexpr uint32_t kWalkBits = 4, kWalksPerTree = 1u << kWalkBits;
uint32_t Ticket(uint32_t slot, uint32_t walk) { return (slot << kWalkBits) | walk; }
uint32_t SlotOf(uint32_t ticket) { return ticket >> kWalkBits; }
uint32_t WalkOf(uint32_t ticket) { return ticket & (kWalksPerTree - 1); }

}  // namespace

struct PuRole::Tree {
    Fiber fiber{256 * 1024};
    TraceContext ctx{0};  // the remote walk keeps its mailbox per ray, not per object
    RenderStats stats;
    uint32_t k = 0;
    uint32_t pending = 0;   // lists asked for and not yet in
    bool waiting = false;   // suspended until they are
    int firstAu = -1;
    // The tree's walks: one for a query, several for the shadow rays of one hit point
    // (WalkAnyHits); reused by the tree's queries.
    RemoteWalk walks[kWalksPerTree];
    std::vector<Candidate> local;     // lists from this rank's own AU
    // --cache-cells: per AU, the boxes the current window needs, and the AUs walked here.
    std::vector<std::unordered_map<uint32_t, BoxPtr>> fetched;
    std::vector<uint32_t> boxes;
    std::vector<int> walkedHere;
    // --intersect-tree: per walk, the nearest hit of the window handed to the group so far.
    Hit treeFound[kWalksPerTree];
};

PuRole::PuRole(Router& router, const RankLayout& layout, const RoleSettings& options,
               const Scene& scene, const FrameSpec& frame, const PuSetView& view,
               const FaceSource* localStore)
    : router_(router),
      layout_(layout),
      options_(options),
      frame_(frame),
      view_(view),
      localStore_(localStore),
      localAu_(layout.auIndex[size_t(router.Rank())]),
      cache_(options.dist.cacheCells > 0   ? size_t(options.dist.cacheCells)
             : options.dist.cacheBytes > 0 ? SIZE_MAX
                                           : 0,
             options.dist.cacheBytes > 0 ? size_t(options.dist.cacheBytes) : SIZE_MAX) {
    accel_ = std::make_unique<PuAccelerator>(*this);
    renderer_ = std::make_unique<Renderer>(scene, *accel_, options.render, frame);
    buffers_.Resize(frame.GridWidth(), frame.GridHeight(), options.render.aovCost);
    outbox_.resize(layout.aus.size());
    boxOutbox_.resize(layout.aus.size());
    owed_.assign(layout.aus.size(), 0);
    int maxBits = 0;
    while ((2 << maxBits) <= options.dist.intersectTree) ++maxBits;
    treeBits_ = layout.PuSubcubeBits(router.Rank(), maxBits);
}

PuRole::~PuRole() = default;

void PuRole::OnWork(const std::vector<char>& m) {
    const MsgHeader& h = HeaderOf(m);
    const WorkRange* ranges = ItemsOf<WorkRange>(m);
    askedForWork_ = false;
    if (h.count == 0) noMoreWork_ = true;  // the host has nothing left
    for (uint32_t i = 0; i < h.count; ++i) {
        for (uint32_t k = ranges[i].first; k < ranges[i].first + ranges[i].count; ++k) input_.push_back(k);
    }
}

void PuRole::OnReply(const std::vector<char>& m) {
    const MsgHeader& h = HeaderOf(m);
    const ReplyEntry* entries = ItemsOf<ReplyEntry>(m);
    const Candidate* cands = reinterpret_cast<const Candidate*>(entries + h.count);
    const int au = layout_.auIndex[size_t(h.src)];
    for (uint32_t i = 0; i < h.count; ++i) {
        Tree& t = *trees_.at(SlotOf(entries[i].ticket));
        if (!t.waiting || t.pending == 0) throw std::runtime_error("object lists for a ray that asked for none");
        t.walks[WalkOf(entries[i].ticket)].Add(cands, entries[i].nCandidates);
        t.ctx.counters.steps += entries[i].steps;
        cands += entries[i].nCandidates;
        Answered(t, entries[i].ticket, au);
    }
}

void PuRole::Answered(Tree& t, uint32_t ticket, int au) {
    if (au >= 0) --owed_[size_t(au)];
    if (--t.pending == 0) {
        ready_.push_back(SlotOf(ticket));  // every list of its window is in: the tree goes on
        --waitingTrees_;
    }
}

void PuRole::OnBoxReply(const std::vector<char>& m) {
    const MsgHeader& h = HeaderOf(m);
    const BoxReplyEntry* entries = ItemsOf<BoxReplyEntry>(m);
    // The blocks follow the entries; copied out, as the entries leave them unaligned.
    const char* blocks = reinterpret_cast<const char*>(entries + h.count);
    const int au = layout_.auIndex[size_t(h.src)];
    for (uint32_t i = 0; i < h.count; ++i) {
        const BoxReplyEntry& e = entries[i];
        auto box = std::make_shared<CachedBox>();
        std::copy(std::begin(e.start), std::end(e.start), box->start);
        box->blocks.resize(e.start[kFaceKinds]);
        std::memcpy(box->blocks.data(), blocks, box->blocks.size() * sizeof(FaceBlock));
        blocks += box->blocks.size() * sizeof(FaceBlock);
        cache_.Insert(uint32_t(au), e.box, box);
        Tree& t = *trees_.at(SlotOf(e.ticket));
        if (t.pending == 0) throw std::runtime_error("a box for a ray that asked for none");
        t.fetched[size_t(au)][e.box] = std::move(box);
        Answered(t, e.ticket, au);
    }
}

Hit PuRole::Walk(const Ray& ray, bool anyHit, TraceContext& ctx) {
    Tree& tree = *trees_[running_];
    const uint32_t ticket = Ticket(running_, 0);
    // A tree's queries run one after another on its fiber, so one walk object serves all.
    RemoteWalk& walk = tree.walks[0];
    if (walk.Begin(view_, ray, anyHit, ctx.counters)) return walk.Result();
    std::vector<Candidate>& local = tree.local;
    AuCounters localCounters;
    const bool caching = Caching();
    if (caching && tree.fetched.size() != layouts_.size()) tree.fetched.resize(layouts_.size());
    for (;;) {
        ++counters_.windows;
        const SetRayFrame& f = walk.Frame();
        tree.walkedHere.clear();
        for (int unit : walk.Units()) {
            if (tree.firstAu < 0) tree.firstAu = unit;
            if (caching && walk.Bricks() && unit != localAu_) {
                // Walk the AU's boxes here: first find the boxes the window passes through,
                // then ask for those not cached; their faces are read once all are in.
                const UnitLayout& lay = layouts_[size_t(unit)];
                auto& fetched = tree.fetched[size_t(unit)];
                fetched.clear();
                tree.boxes.clear();
                AuCounters unused;
                CollectFromBoxes(lay.grids, BoxCollector{&lay.nonEmpty, &tree.boxes}, lay.faceBox, f,
                                 walk.WindowStart(), walk.WindowEnd(), local, unused);
                for (uint32_t box : tree.boxes) {
                    if (fetched.count(box)) continue;
                    if (BoxPtr p = cache_.Find(uint32_t(unit), box)) {
                        fetched[box] = std::move(p);
                        continue;
                    }
                    fetched[box] = nullptr;  // asked for
                    boxOutbox_[size_t(unit)].push_back(BoxRequest{ticket, box});
                    ++owed_[size_t(unit)];
                    ++tree.pending;
                    ++counters_.requests;
                    ++counters_.boxRequests;
                }
                tree.walkedHere.push_back(unit);
                continue;
            }
            AskUnit(tree, walk, ticket, unit, local, localCounters);
        }
        if (tree.pending > 0) WaitForLists(tree);
        for (int unit : tree.walkedHere) {
            const UnitLayout& lay = layouts_[size_t(unit)];
            local.clear();
            CollectFromBoxes(lay.grids, FetchedContents{&lay.nonEmpty, &tree.fetched[size_t(unit)]},
                             lay.faceBox, f, walk.WindowStart(), walk.WindowEnd(), local, localCounters);
            walk.Add(local.data(), local.size());
        }
        if (treeBits_ == 0) {
            if (walk.Advance(ctx.counters)) break;
        } else if (ShareWindow(walk)) {
            ShareTests(tree, walk, ticket, ctx.counters);
            WaitForLists(tree);
            if (walk.AdvanceWith(tree.treeFound[0], ctx.counters)) break;
        } else if (walk.AdvanceGathered(ctx.counters)) {
            break;
        }
    }
    ctx.counters.steps += localCounters.steps;
    ctx.counters.rejectedByFace += localCounters.rejected;
    return walk.Result();
}

void PuRole::AskUnit(Tree& tree, RemoteWalk& walk, uint32_t ticket, int unit,
                     std::vector<Candidate>& local, AuCounters& localCounters) {
    if (unit == localAu_ && localStore_) {
        // This rank holds the slices itself (merged roles): no message.
        local.clear();
        localStore_->Collect(walk.Frame(), walk.WindowStart(), walk.WindowEnd(), walk.Bricks(),
                             local, localCounters);
        walk.Add(local.data(), local.size());
        ++counters_.localRequests;
        return;
    }
    const Ray& ray = walk.GetRay();
    ListRequest r;
    r.ticket = ticket;
    r.o[0] = ray.origin.x, r.o[1] = ray.origin.y, r.o[2] = ray.origin.z;
    r.d[0] = ray.dir.x, r.d[1] = ray.dir.y, r.d[2] = ray.dir.z;
    r.ta = walk.WindowStart();
    r.tb = walk.WindowEnd();
    r.flags = walk.Bricks() ? kRequestBricks : 0;
    outbox_[size_t(unit)].push_back(r);
    ++owed_[size_t(unit)];
    ++tree.pending;
    ++counters_.requests;
}

void PuRole::WaitForLists(Tree& tree) {
    tree.waiting = true;
    ++waitingTrees_;
    Fiber::Yield();  // resumed by Step once every list is in
    tree.waiting = false;
}

void PuRole::WalkAnyHits(const Ray* rays, size_t n, TraceContext& ctx, bool* occluded) {
    // With the cell cache the PU walks the AUs' boxes itself, one query at a time (Walk).
    const bool caching = Caching();
    if (caching || n == 1) {
        for (size_t i = 0; i < n; ++i) occluded[i] = Walk(rays[i], true, ctx).Valid();
        return;
    }
    const uint32_t slot = running_;  // this fiber's tree (Step sets running_ when it resumes it)
    Tree& tree = *trees_[slot];
    for (size_t first = 0; first < n; first += kWalksPerTree) {
        const size_t count = std::min<size_t>(kWalksPerTree, n - first);
        std::vector<Candidate>& local = tree.local;
        AuCounters localCounters;
        bool going[kWalksPerTree];
        size_t left = 0;
        for (size_t w = 0; w < count; ++w) {
            going[w] = !tree.walks[w].Begin(view_, rays[first + w], true, ctx.counters);
            left += going[w];
        }
        // Round by round: every walk still going asks for its window, the tree waits once for
        // all the lists, then each tests what came (each walk exact on its own, RemoteWalk).
        while (left > 0) {
            for (size_t w = 0; w < count; ++w) {
                if (!going[w]) continue;
                ++counters_.windows;
                RemoteWalk& walk = tree.walks[w];
                for (int unit : walk.Units()) {
                    if (tree.firstAu < 0) tree.firstAu = unit;
                    AskUnit(tree, walk, Ticket(slot, uint32_t(w)), unit, local, localCounters);
                }
            }
            if (tree.pending > 0) WaitForLists(tree);
            // --intersect-tree: the long windows go to the group, all before one wait.
            bool shared[kWalksPerTree] = {};
            for (size_t w = 0; w < count; ++w) {
                if (going[w] && ShareWindow(tree.walks[w])) {
                    ShareTests(tree, tree.walks[w], Ticket(slot, uint32_t(w)), ctx.counters);
                    shared[w] = true;
                }
            }
            if (tree.pending > 0) WaitForLists(tree);
            for (size_t w = 0; w < count; ++w) {
                if (!going[w]) continue;
                RemoteWalk& walk = tree.walks[w];
                const bool over = shared[w]        ? walk.AdvanceWith(tree.treeFound[w], ctx.counters)
                                  : treeBits_ > 0 ? walk.AdvanceGathered(ctx.counters)
                                                  : walk.Advance(ctx.counters);
                if (over) {
                    going[w] = false;
                    --left;
                }
            }
        }
        for (size_t w = 0; w < count; ++w) occluded[first + w] = tree.walks[w].Result().Valid();
        ctx.counters.steps += localCounters.steps;
        ctx.counters.rejectedByFace += localCounters.rejected;
    }
}

bool PuRole::ShareWindow(RemoteWalk& walk) const {
    return treeBits_ > 0 && walk.Gather() > size_t(std::max(0, options_.dist.intersectTreeMin));
}

void PuRole::ShareTests(Tree& tree, RemoteWalk& walk, uint32_t ticket, TraceCounters& counters) {
    const Ray& ray = walk.GetRay();
    const bool anyHit = walk.AnyHit();
    const int me = router_.Rank();
    const size_t group = size_t(1) << treeBits_;
    std::vector<Candidate> share;
    TestJob job;
    job.root = me;
    job.ticket = ticket;
    job.bits = uint32_t(treeBits_);
    job.o[0] = ray.origin.x, job.o[1] = ray.origin.y, job.o[2] = ray.origin.z;
    job.d[0] = ray.dir.x, job.d[1] = ray.dir.y, job.d[2] = ray.dir.z;
    job.tMin = ray.t.min;
    job.tMax = ray.t.max;
    job.anyHit = anyHit;
    job.shadow = ray.shadow;
    for (size_t r = 1; r < group; ++r) {
        walk.Share(r, group, share);
        job.nCandidates = uint32_t(share.size());
        router_.Send(me ^ int(r), kMsgTestJob, 0, 1, &job, sizeof(TestJob), share.data(),
                     share.size() * sizeof(Candidate));
    }
    walk.Share(0, group, share);
    tree.treeFound[WalkOf(ticket)] = RemoteWalk::TestShare(view_, ray, anyHit, share.data(), share.size(), counters);
    // The root's children in the reduction tree (binomial, along the subcube's links): the
    // ranks across each of its bits, each owing the hit of its subtree.
    tree.pending += uint32_t(treeBits_);
    ++counters_.treeJobs;
    counters_.treeCandidates += walk.Gathered().size();
}

PuRole::MemberJob& PuRole::Member(int root, uint32_t ticket) {
    auto [it, made] = memberJobs_.try_emplace({root, ticket});
    if (made) {
        // Relative index r in the group; its children are r + 2^l for 2^l below r's lowest
        // set bit (r is never 0 here: the root keeps its own state in the tree).
        const uint32_t r = uint32_t(router_.Rank() ^ root);
        it->second.childrenLeft = __builtin_ctz(r);
    }
    return it->second;
}

void PuRole::SendUpIfDone(int root, uint32_t ticket) {
    auto it = memberJobs_.find({root, ticket});
    if (it == memberJobs_.end() || !it->second.tested || it->second.childrenLeft > 0) return;
    const uint32_t r = uint32_t(router_.Rank() ^ root);
    const int parent = root ^ int(r & (r - 1));  // across r's lowest set bit: a neighbour
    TestResult res;
    res.ticket = ticket;
    res.root = root;
    res.t = it->second.best.t;
    res.primId = it->second.best.primId;
    router_.Send(parent, kMsgTestResult, 0, 1, &res, sizeof(TestResult));
    memberJobs_.erase(it);
}

void PuRole::OnTestJob(const std::vector<char>& m) {
    const TestJob& job = ItemsOf<TestJob>(m)[0];
    CHECK_LE(sizeof(MsgHeader) + sizeof(TestJob) + size_t(job.nCandidates) * sizeof(Candidate), m.size());
    // The candidates follow the job, aligned as its fields are (messages are built aligned).
    const Candidate* share = reinterpret_cast<const Candidate*>(&job + 1);
    Ray ray;
    ray.origin = Vec3(job.o[0], job.o[1], job.o[2]);
    ray.dir = Vec3(job.d[0], job.d[1], job.d[2]);
    ray.t = Interval{job.tMin, job.tMax};
    ray.shadow = job.shadow != 0;
    TraceCounters counters;
    const Hit found = RemoteWalk::TestShare(view_, ray, job.anyHit != 0, share, job.nCandidates, counters);
    ++counters_.treeShares;
    counters_.treeTests += counters.attempted;
    MemberJob& mj = Member(job.root, job.ticket);
    if (found.Valid() && Closer(found.t, found.primId, mj.best)) mj.best = found;
    mj.tested = true;
    SendUpIfDone(job.root, job.ticket);
}

void PuRole::OnTestResult(const std::vector<char>& m) {
    const TestResult& res = ItemsOf<TestResult>(m)[0];
    const Hit found{res.t, res.primId};
    if (res.root == router_.Rank()) {
        Tree& t = *trees_.at(SlotOf(res.ticket));
        if (!t.waiting || t.pending == 0) throw std::runtime_error("intersection results for a ray that shared none");
        Hit& best = t.treeFound[WalkOf(res.ticket)];
        if (found.Valid() && Closer(found.t, found.primId, best)) best = found;
        Answered(t, res.ticket, -1);
        return;
    }
    MemberJob& mj = Member(res.root, res.ticket);
    if (found.Valid() && Closer(found.t, found.primId, mj.best)) mj.best = found;
    --mj.childrenLeft;
    SendUpIfDone(res.root, res.ticket);
}

void PuRole::StartTree(uint32_t k) {
    uint32_t slot;
    if (!freeTrees_.empty()) {
        slot = freeTrees_.back();
        freeTrees_.pop_back();
    } else {
        slot = uint32_t(trees_.size());
        trees_.push_back(std::make_unique<Tree>());
    }
    Tree& t = *trees_[slot];
    t.k = k;
    t.pending = 0;
    t.waiting = false;
    t.firstAu = -1;
    t.stats = RenderStats{};
    t.ctx.counters = TraceCounters{};
    // Two pointers only: std::function keeps them in place instead of allocating a closure for
    // every start ray.
    t.fiber.Start([this, &t] {
        const uint32_t gw = uint32_t(frame_.GridWidth());
        renderer_->TracePoint(int(t.k % gw), int(t.k / gw), buffers_, t.ctx, t.stats);
    });
    ready_.push_back(slot);
    ++counters_.startRays;
}

void PuRole::FinishTree(Tree& t) {
    const size_t k = t.k;
    PointResult r{};
    r.k = t.k;
    r.primId = buffers_.ids[k];
    r.t = buffers_.t[k];
    r.cosine = buffers_.cosine[k];
    r.color[0] = buffers_.color[k].x, r.color[1] = buffers_.color[k].y, r.color[2] = buffers_.color[k].z;
    if (buffers_.HasCost()) {  // --aov cost
        r.cost[0] = buffers_.cost[k].x, r.cost[1] = buffers_.cost[k].y, r.cost[2] = buffers_.cost[k].z;
    }
    r.firstAu = t.firstAu;
    r.rays = uint32_t(t.stats.Total().rays);
    results_.push_back(r);
    stats_ += t.stats;
}

bool PuRole::Step() {
    bool did = false;
    const size_t inFlight = size_t(std::max(1, options_.dist.inFlight));
    // Begin new trees while there is room; then run every tree whose lists are in, and the
    // trees those give back, until all of them wait.
    while (!input_.empty() && trees_.size() - freeTrees_.size() < inFlight) {
        StartTree(input_.front());
        input_.pop_front();
        did = true;
    }
    counters_.inputQueueMax = std::max<uint64_t>(counters_.inputQueueMax, input_.size());
    counters_.waitQueueMax = std::max<uint64_t>(counters_.waitQueueMax, waitingTrees_);
    counters_.inputQueueSum += double(input_.size());
    counters_.waitQueueSum += double(waitingTrees_);
    ++counters_.samples;
    while (!ready_.empty()) {
        std::vector<uint32_t> batch;
        batch.swap(ready_);
        for (size_t i = 0; i < batch.size(); ++i) {
            // Fetch ahead what the trees after this one resume on: two ahead the tree itself
            // (its fiber, counters and first walk), one ahead its saved frames, whose
            // address the tree holds. Thousands of trees leave each one cold in the caches
            // by the time it runs again (docs/performance.md, session 5).
            if (i + 2 < batch.size()) {
                const char* next = reinterpret_cast<const char*>(trees_[batch[i + 2]].get());
                for (size_t b = 0; b < kTreePrefetchBytes; b += 64) __builtin_prefetch(next + b, 1, 3);
            }
            if (i + 1 < batch.size()) trees_[batch[i + 1]]->fiber.Prefetch(kFramesPrefetchBytes);
            const uint32_t slot = batch[i];
            running_ = slot;
            Tree& t = *trees_[slot];
            t.fiber.Resume();
            did = true;
            if (t.fiber.Finished()) {
                FinishTree(t);
                freeTrees_.push_back(slot);
                if (!input_.empty()) {
                    StartTree(input_.front());
                    input_.pop_front();
                }
            }
            FlushRequests(false);
        }
    }
    FlushRequests(true);
    // Partial messages of results only once no start ray waits here: the host may be
    // waiting for them to hand out more.
    FlushResults(input_.empty());
    if (options_.dist.schedule == Schedule::kOnDemand) AskForWork();
    counters_.cacheHits = cache_.Hits();
    counters_.cacheMisses = cache_.Misses();
    counters_.cacheEvictions = cache_.Evictions();
    counters_.cachePeakBytes = cache_.PeakBytes();
    return did;
}

namespace {

// Sends `items` from the front in messages of `per` (and, when `all`, the rest in a last
// smaller one), then erases what went out in one go rather than once a message.
template <class T, class SendFn>
void SendFromFront(std::vector<T>& items, size_t per, bool all, SendFn send) {
    size_t sent = 0;
    while (items.size() - sent >= per || (all && items.size() > sent)) {
        const size_t n = std::min(items.size() - sent, per);
        send(items.data() + sent, n);
        sent += n;
    }
    items.erase(items.begin(), items.begin() + long(sent));
}

}  // namespace

void PuRole::FlushRequests(bool all) {
    const size_t batch = size_t(std::max(1, options_.dist.batch));
    const uint32_t me = uint32_t(router_.Rank());
    for (size_t unit = 0; unit < boxOutbox_.size(); ++unit) {
        // Box requests go to the AU directly: the PU knows its boxes from its layout.
        SendFromFront(boxOutbox_[unit], batch, all, [&](const BoxRequest* r, size_t n) {
            router_.Send(layout_.aus[unit], kMsgBoxRequest, me, uint32_t(n), r, n * sizeof(BoxRequest));
            ++counters_.requestMessages;
        });
    }
    for (size_t unit = 0; unit < outbox_.size(); ++unit) {
        const int au = layout_.aus[unit];
        SendFromFront(outbox_[unit], batch, all, [&](const ListRequest* r, size_t n) {
            if (layout_.controller >= 0) {
                router_.Send(layout_.controller, kMsgControllerRequest, uint32_t(au), uint32_t(n), r,
                             n * sizeof(ListRequest));
            } else {
                router_.Send(au, kMsgListRequest, me, uint32_t(n), r, n * sizeof(ListRequest));
            }
            ++counters_.requestMessages;
        });
    }
}

void PuRole::FlushResults(bool all) {
    SendFromFront(results_, kResultsPerMessage, all, [&](const PointResult* r, size_t n) {
        router_.Send(0, kMsgResults, 0, uint32_t(n), r, n * sizeof(PointResult));
    });
}

void PuRole::AskForWork() {
    if (askedForWork_ || noMoreWork_) return;
    const size_t inFlight = size_t(std::max(1, options_.dist.inFlight));
    const size_t have = input_.size() + (trees_.size() - freeTrees_.size());
    // Ask early, while half the trees are still in flight, so the next start rays arrive
    // before the PU runs dry.
    if (have > inFlight / 2) return;
    router_.Send(0, kMsgWorkRequest, uint32_t(2 * inFlight - have), 0, nullptr, 0);
    askedForWork_ = true;
}

std::vector<int> PuRole::AusOwing() const {
    std::vector<int> ranks;
    for (size_t u = 0; u < owed_.size(); ++u) {
        if (owed_[u] > 0) ranks.push_back(layout_.aus[u]);
    }
    // --intersect-tree: a walk may wait for its group's hits instead; name its children.
    if (ranks.empty() && treeBits_ > 0) {
        for (int b = 0; b < treeBits_; ++b) ranks.push_back(router_.Rank() ^ (1 << b));
    }
    return ranks;
}

}  // namespace setmpi
