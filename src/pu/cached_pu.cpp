#include "pu/cached_pu.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace setmpi {
namespace {

// A PU asks for work once it holds fewer than kBandsLow bands besides the one it traces, for
// up to kBandsAsked: on the hypercube its request and the answer are forwarded by ranks that
// trace bands themselves, and answer their messages every few tiles (SetPoll), within a
// time slice of the cores they share; a band at 2049-3073 points a row is some 30-60 ms of
// one core. Fewer bands held means a shorter tail: when the host runs out, the PUs still
// trace what they hold while others have nothing left.
constexpr uint32_t kBandsLow = 2, kBandsAsked = 4;

// Results go back in messages of at most this many points (48 KB).
constexpr size_t kResultsPerMessage = 1024;

}  // namespace

uint32_t CachedPu::BandPoints(const FrameSpec& frame) {
    return uint32_t(Renderer::kTileSide) * uint32_t(frame.GridWidth());
}

CachedPu::CachedPu(Router& router, const RoleSettings& options, const Scene& scene,
                   const FrameSpec& frame, const Accelerator& accel)
    : router_(router),
      options_(options),
      frame_(frame),
      renderer_(scene, accel, options.render, frame) {}

void CachedPu::OnWork(const std::vector<char>& m) {
    const MsgHeader& h = HeaderOf(m);
    const WorkRange* ranges = ItemsOf<WorkRange>(m);
    askedForWork_ = false;
    if (h.count == 0) noMoreWork_ = true;  // the host has nothing left
    const uint32_t band = BandPoints(frame_), gw = uint32_t(frame_.GridWidth());
    for (uint32_t i = 0; i < h.count; ++i) {
        const WorkRange& r = ranges[i];
        // The host deals whole bands (the last may be shorter): the tiles of the packets are
        // then the single process's, and so are the steps.
        if (r.first % band != 0 || (r.count % gw) != 0) {
            throw std::runtime_error("start rays " + std::to_string(r.first) + " + " +
                                     std::to_string(r.count) + " from rank " +
                                     std::to_string(h.src) + " are not whole bands of " +
                                     std::to_string(band));
        }
        for (uint32_t k = r.first; k < r.first + r.count; k += band) {
            input_.push_back(WorkRange{k, std::min(band, r.first + r.count - k)});
        }
        queued_ += r.count;
    }
}

bool CachedPu::Step() {
    AskForWork();
    if (input_.empty()) return false;
    const WorkRange r = input_.front();
    input_.pop_front();
    queued_ -= r.count;
    AskForWork();  // ahead: the next bands come while this one is traced
    const uint32_t gw = uint32_t(frame_.GridWidth());
    std::vector<int> rows;
    for (uint32_t row = r.first / gw; row < (r.first + r.count) / gw; ++row) rows.push_back(int(row));
    // The buffers hold the band only: a PU needs no image of its own.
    buffers_.ResizeBand(int(gw), rows.front(), int(rows.size()));
    RenderStats band;
    renderer_.RenderRows(rows, buffers_, band, nullptr);
    stats_ += band;
    counters_.startRays += r.count;

    std::vector<PointResult> results(r.count);
    for (uint32_t q = 0; q < r.count; ++q) {
        const size_t k = buffers_.At(size_t(r.first) + q);
        PointResult& p = results[q];
        p.k = r.first + q;
        p.primId = buffers_.ids[k];
        p.t = buffers_.t[k];
        p.cosine = buffers_.cosine[k];
        p.color[0] = buffers_.color[k].x, p.color[1] = buffers_.color[k].y,
        p.color[2] = buffers_.color[k].z;
        p.cost[0] = buffers_.cost[k].x, p.cost[1] = buffers_.cost[k].y,
        p.cost[2] = buffers_.cost[k].z;
    }
    // The band's rays ride on its first point: the host checks their sum against the PUs'.
    results[0].rays = uint32_t(band.Total().rays);
    // In messages below the transports' eager limit (TCP's is 64 KB): a larger one waits for
    // this rank's next MPI call to move, and the host would spin in its receive meanwhile
    // (np 2 over TCP took twice as long with one message a band).
    for (size_t at = 0; at < results.size(); at += kResultsPerMessage) {
        const size_t n = std::min(kResultsPerMessage, results.size() - at);
        router_.Send(0, kMsgResults, 0, uint32_t(n), results.data() + at, n * sizeof(PointResult));
    }
    return true;
}

void CachedPu::AskForWork() {
    if (options_.dist.schedule != Schedule::kOnDemand) return;  // the host deals in turn
    if (askedForWork_ || noMoreWork_ || input_.size() >= kBandsLow) return;
    router_.Send(0, kMsgWorkRequest, kBandsAsked * BandPoints(frame_) - queued_, 0, nullptr, 0);
    askedForWork_ = true;
}

}  // namespace setmpi
