// An auxiliary unit (dissertation 8.3.5, PARALLEL_SET step 4): it holds the extent faces of
// its share of the slices (AuStore) and answers each message of <ray, window> requests with
// one message of object lists, in the order the requests came; with --cache-cells, requests
// for whole boxes with the boxes' faces.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "au/au_store.h"
#include "dist/router.h"

namespace setmpi {

// What one AU counted (reported by the rows of kRankStats, app/rank_totals.cpp).
struct AuRoleCounters {
    AuCounters store;          // requests served, steps, faces rejected, candidates sent
    uint64_t messages = 0;     // request messages answered
    uint64_t queueMax = 0;     // requests waiting when a round of serving began
    double queueSum = 0;
    uint64_t samples = 0;
};

class AuRole {
public:
    AuRole(Router& router, const AuStore& store) : router_(router), store_(store) {}
    void OnRequests(std::vector<char> message) { queued_ += HeaderOf(message).count; queue_.push_back(std::move(message)); }
    // Answers every queued message. Returns whether there was any.
    bool Serve();
    const AuRoleCounters& Counters() const { return counters_; }
    const AuStore& Store() const { return store_; }

private:
    Router& router_;
    const AuStore& store_;
    std::deque<std::vector<char>> queue_;
    uint64_t queued_ = 0;
    AuRoleCounters counters_;
    void ServeBoxes(const std::vector<char>& message);
    std::vector<ReplyEntry> entries_;
    std::vector<Candidate> cands_;
    std::vector<BoxReplyEntry> boxEntries_;
    std::vector<FaceBlock> boxBlocks_;
};

}  // namespace setmpi
