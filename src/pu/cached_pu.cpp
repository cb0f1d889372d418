#include "pu/cached_pu.h"

#include <algorithm>
#include <cstring>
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

// Results go back in messages of at most this many bytes of points (BandResults).
constexpr size_t kResultBytesPerMessage = 48 * 1024;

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
    buffers_.ResizeBand(int(gw), rows.front(), int(rows.size()), options_.render.aovCost);
    RenderStats band;
    renderer_.RenderRows(rows, buffers_, band, nullptr);
    stats_ += band;
    counters_.startRays += r.count;

    // In messages below the transports' eager limit (TCP's is 64 KB): a larger one waits for
    // this rank's next MPI call to move, and the host would spin in its receive meanwhile
    // (np 2 over TCP took twice as long with one message a band). The band's rays ride on its
    // first message: the host checks their sum against the PUs'.
    const bool cost = options_.render.aovCost;
    const size_t perMessage = kResultBytesPerMessage / BandPointBytes(cost);
    std::vector<char> tail;
    for (uint32_t at = 0; at < r.count; at += uint32_t(perMessage)) {
        const uint32_t n = uint32_t(std::min<size_t>(perMessage, r.count - at));
        const size_t k = buffers_.At(size_t(r.first) + at);
        BandResults head{r.first + at, at == 0 ? uint32_t(band.Total().rays) : 0u, cost ? 1u : 0u, 0u};
        PackBandPoints(buffers_, k, n, cost, head, tail);
        router_.Send(0, kMsgBandResults, 0, n, &head, sizeof head, tail.data(), tail.size());
    }
    return true;
}

void PackBandPoints(const FrameBuffers& b, size_t k, uint32_t n, bool cost, BandResults& head,
                    std::vector<char>& tail) {
    // Points equal to the one before them, bit for bit in every field, continue its run.
    auto same = [&](size_t i, size_t j) {
        return b.ids[i] == b.ids[j] && std::memcmp(&b.t[i], &b.t[j], sizeof(float)) == 0 &&
               std::memcmp(&b.cosine[i], &b.cosine[j], sizeof(float)) == 0 &&
               std::memcmp(&b.color[i], &b.color[j], sizeof(Vec3)) == 0 &&
               (!cost || std::memcmp(&b.cost[i], &b.cost[j], sizeof(Vec3)) == 0);
    };
    std::vector<uint32_t> runs;  // their lengths
    for (uint32_t i = 0; i < n; ++i) {
        if (i > 0 && same(k + i, k + i - 1)) {
            ++runs.back();
        } else {
            runs.push_back(1);
        }
    }
    const bool asRuns = runs.size() * BandRunBytes(cost) < size_t(n) * BandPointBytes(cost);
    head.runs = asRuns ? uint32_t(runs.size()) : 0u;
    tail.resize(asRuns ? runs.size() * BandRunBytes(cost) : size_t(n) * BandPointBytes(cost));
    char* to = tail.data();
    auto put = [&](const void* from, size_t bytes) {
        std::memcpy(to, from, bytes);
        to += bytes;
    };
    if (!asRuns) {
        put(b.ids.data() + k, n * sizeof(int32_t));
        put(b.t.data() + k, n * sizeof(float));
        put(b.cosine.data() + k, n * sizeof(float));
        put(b.color.data() + k, n * sizeof(Vec3));
        if (cost) put(b.cost.data() + k, n * sizeof(Vec3));
        return;
    }
    size_t p = k;
    for (const uint32_t len : runs) {
        put(&len, sizeof len);
        put(&b.ids[p], sizeof(int32_t));
        put(&b.t[p], sizeof(float));
        put(&b.cosine[p], sizeof(float));
        put(&b.color[p], sizeof(Vec3));
        if (cost) put(&b.cost[p], sizeof(Vec3));
        p += len;
    }
}

void CachedPu::AskForWork() {
    if (options_.dist.schedule != Schedule::kOnDemand) return;  // the host deals in turn
    if (askedForWork_ || noMoreWork_ || input_.size() >= kBandsLow) return;
    router_.Send(0, kMsgWorkRequest, kBandsAsked * BandPoints(frame_) - queued_, 0, nullptr, 0);
    askedForWork_ = true;
}

}  // namespace setmpi
