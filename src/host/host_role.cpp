#include "host/host_role.h"

#include <algorithm>
#include <cstring>

#include "common/util/check.h"
#include "common/util/errors.h"

namespace setmpi {

HostRole::HostRole(Router& router, const RankLayout& layout, const RoleSettings& options,
                   FrameBuffers& buffers, ProgressBar* progress)
    : router_(router), layout_(layout), options_(options), buffers_(buffers), progress_(progress) {
    total_ = uint32_t(size_t(buffers.gridWidth) * size_t(buffers.gridHeight));
    if (options.dist.scheme == Scheme::kCached) {
        band_ = uint32_t(Renderer::kTileSide) * uint32_t(buffers.gridWidth);
    }
    seen_.assign(total_, 0);
    owner_.assign(total_, 0);
    outstanding_.assign(size_t(layout.size), 0);
    if (options.render.aovCost) buffers.firstAu.assign(total_, -1);
}

void HostRole::Give(int pu, uint32_t n) {
    // The cached scheme's PUs trace whole bands of rows (pu/cached_pu.h): deal in bands.
    if (band_ > 0) n = std::max(band_, n / band_ * band_);
    n = std::min(n, total_ - next_);
    WorkRange r{next_, n};
    for (uint32_t k = next_; k < next_ + n; ++k) owner_[k] = uint32_t(pu);
    next_ += n;
    outstanding_[size_t(pu)] += n;
    // An empty range tells an asking PU that the queue is empty.
    router_.Send(pu, kMsgWork, 0, n ? 1 : 0, &r, n ? sizeof r : 0);
}

void HostRole::OnWorkRequest(const std::vector<char>& m) {
    const MsgHeader& h = HeaderOf(m);
    // Guided self-scheduling: at most half of an even share of what is left, so the last
    // start rays spread over all PUs instead of going to the first that asks.
    const uint32_t left = total_ - next_;
    const uint32_t share = std::max<uint32_t>(16, left / uint32_t(2 * std::max<size_t>(1, layout_.pus.size())));
    Give(h.src, std::min(h.aux, share));
}

void HostRole::OnResults(const std::vector<char>& m) {
    const MsgHeader& h = HeaderOf(m);
    const PointResult* r = ItemsOf<PointResult>(m);
    const uint64_t raysBefore = raysReported_;  // the progress bar counts this message's rays
    for (uint32_t i = 0; i < h.count; ++i) {
        const uint32_t k = r[i].k;
        Accept(k, h.src);
        buffers_.ids[k] = r[i].primId;
        buffers_.t[k] = r[i].t;
        buffers_.cosine[k] = r[i].cosine;
        buffers_.color[k] = Vec3(r[i].color[0], r[i].color[1], r[i].color[2]);
        if (buffers_.HasCost()) buffers_.cost[k] = Vec3(r[i].cost[0], r[i].cost[1], r[i].cost[2]);
        if (!buffers_.firstAu.empty()) buffers_.firstAu[k] = r[i].firstAu;
        raysReported_ += r[i].rays;
    }
    received_ += h.count;
    if (progress_) progress_->Advance(h.count, raysReported_ - raysBefore);
}

void HostRole::Accept(uint32_t k, int src) {
    if (k >= next_) {
        throw RuntimeFailure("rank " + std::to_string(src) + " returned start ray " +
                             std::to_string(k) + ", which was never handed out");
    }
    if (seen_[k]) {
        throw RuntimeFailure("start ray " + std::to_string(k) + " came back twice (from rank " +
                             std::to_string(src) + ")");
    }
    seen_[k] = 1;
    --outstanding_[owner_[k]];
}

void HostRole::OnBandResults(const std::vector<char>& m) {
    const MsgHeader& h = HeaderOf(m);
    BandResults band;
    CHECK_GE(m.size(), sizeof(MsgHeader) + sizeof band);
    std::memcpy(&band, m.data() + sizeof(MsgHeader), sizeof band);
    const size_t n = h.count;
    const bool cost = band.hasCost != 0;
    if (cost != buffers_.HasCost()) {  // the buffers hold --aov cost's channels or not
        throw RuntimeFailure("rank " + std::to_string(h.src) + " sent band results " +
                             (cost ? "with" : "without") + " the cost channels, which this run " +
                             (cost ? "does not keep" : "keeps"));
    }
    const size_t want = band.runs ? size_t(band.runs) * BandRunBytes(cost) : n * BandPointBytes(cost);
    const char* at = m.data() + sizeof(MsgHeader) + sizeof band;
    // Runs of equal points must cover the n points exactly, none of them empty.
    bool covered = m.size() == sizeof(MsgHeader) + sizeof band + want;
    if (covered && band.runs) {
        uint64_t points = 0;
        for (uint32_t i = 0; i < band.runs && covered; ++i) {
            uint32_t len;
            std::memcpy(&len, at + i * BandRunBytes(cost), sizeof len);
            covered = len > 0;
            points += len;
        }
        covered = covered && points == n;
    }
    if (!covered || uint64_t(band.first) + n > next_) {
        throw RuntimeFailure("rank " + std::to_string(h.src) + " sent band results of points " +
                             std::to_string(band.first) + " to " + std::to_string(band.first + n) +
                             " in " + std::to_string(m.size()) + " bytes" +
                             (band.runs ? " as " + std::to_string(band.runs) + " runs" : std::string()) +
                             ", which do not match");
    }
    for (size_t i = 0; i < n; ++i) Accept(band.first + uint32_t(i), h.src);
    auto take = [&](void* to, size_t bytes) {
        std::memcpy(to, at, bytes);
        at += bytes;
    };
    static_assert(sizeof(Vec3) == 3 * sizeof(float));
    if (band.runs) {
        size_t p = band.first;
        for (uint32_t i = 0; i < band.runs; ++i) {
            uint32_t len;
            int32_t id;
            float t, cosine;
            Vec3 color, pointCost;
            take(&len, sizeof len);
            take(&id, sizeof id);
            take(&t, sizeof t);
            take(&cosine, sizeof cosine);
            take(&color, sizeof color);
            if (cost) take(&pointCost, sizeof pointCost);
            std::fill_n(buffers_.ids.begin() + long(p), len, id);
            std::fill_n(buffers_.t.begin() + long(p), len, t);
            std::fill_n(buffers_.cosine.begin() + long(p), len, cosine);
            std::fill_n(buffers_.color.begin() + long(p), len, color);
            if (cost) std::fill_n(buffers_.cost.begin() + long(p), len, pointCost);
            p += len;
        }
    } else {
        take(buffers_.ids.data() + band.first, n * sizeof(int32_t));
        take(buffers_.t.data() + band.first, n * sizeof(float));
        take(buffers_.cosine.data() + band.first, n * sizeof(float));
        take(buffers_.color.data() + band.first, n * sizeof(Vec3));
        if (cost) take(buffers_.cost.data() + band.first, n * sizeof(Vec3));
    }
    raysReported_ += band.rays;
    received_ += uint32_t(n);
    if (progress_) progress_->Advance(uint32_t(n), band.rays);
}

bool HostRole::Step() {
    if (stopped_) return false;
    bool did = false;
    if (options_.dist.schedule == Schedule::kRoundRobin && next_ < total_) {
        // Dealt in turn, each PU holding at most two windows of trees in flight.
        uint32_t chunk = uint32_t(std::max(1, options_.dist.inFlight / 2));
        uint32_t cap = uint32_t(2 * std::max(1, options_.dist.inFlight));
        if (band_ > 0) {
            // A band each, and the next one dealt while the PU traces it.
            chunk = band_;
            cap = 2 * chunk;
        }
        const size_t n = layout_.pus.size();
        // Round the PUs in turn, giving each a chunk, until every one is at its cap.
        for (size_t full = 0; next_ < total_ && full < n;) {
            const int pu = layout_.pus[turn_];
            turn_ = (turn_ + 1) % n;
            if (outstanding_[size_t(pu)] + chunk <= cap) {
                Give(pu, chunk);
                did = true;
                full = 0;
            } else {
                ++full;
            }
        }
    }
    if (received_ == total_) {
        for (int r = 0; r < layout_.size; ++r) router_.Send(r, kMsgStop, 0, 0, nullptr, 0);
        stopped_ = true;
        did = true;
    }
    return did;
}

std::vector<int> HostRole::PusOwing() const {
    std::vector<int> ranks;
    for (int r = 0; r < layout_.size; ++r) {
        if (outstanding_[size_t(r)] > 0) ranks.push_back(r);
    }
    return ranks;
}

}  // namespace setmpi
