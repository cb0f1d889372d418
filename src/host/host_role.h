// The host (dissertation 8.3.1; the iPSC's cube manager): it keeps the start rays in its
// queue Q1 and hands them to the PUs, on demand (a PU that is running low asks) or
// round-robin (dealt in turn, each PU up to a cap), collects the final intensities into the
// image, checks that every start ray came back exactly once, and tells every rank to stop.
#pragma once

#include <cstdint>
#include <vector>

#include "common/util/progress.h"
#include "dist/rank_layout.h"
#include "common/render/render.h"
#include "dist/dist_settings.h"
#include "dist/router.h"

namespace setmpi {

class HostRole {
public:
    HostRole(Router& router, const RankLayout& layout, const RoleSettings& options,
             FrameBuffers& buffers, ProgressBar* progress);
    void OnWorkRequest(const std::vector<char>& message);
    // Both throw RuntimeFailure on a start ray that comes back twice or was never handed out
    // (and on band results whose size does not match their count).
    void OnResults(const std::vector<char>& message);
    void OnBandResults(const std::vector<char>& message);
    // Deals round-robin; once every result is in, sends the stop. Returns whether it did anything.
    bool Step();
    bool Done() const { return stopped_; }
    // The PUs that hold start rays whose results are not in (the watchdog names them).
    std::vector<int> PusOwing() const;
    uint64_t RaysReported() const { return raysReported_; }
    uint64_t Received() const { return received_; }

private:
    void Give(int pu, uint32_t n);
    // Marks start ray k in (from rank src), checking it was handed out and is not in yet.
    void Accept(uint32_t k, int src);

    Router& router_;
    const RankLayout& layout_;
    const RoleSettings options_;
    FrameBuffers& buffers_;
    ProgressBar* progress_;
    uint32_t total_ = 0, next_ = 0;
    uint32_t band_ = 0;  // the cached scheme's unit of work in grid points (0: single points)
    uint64_t received_ = 0, raysReported_ = 0;
    std::vector<uint8_t> seen_;
    std::vector<uint32_t> outstanding_;  // per rank
    std::vector<uint32_t> owner_;        // per grid point: the PU it went to
    size_t turn_ = 0;                    // round-robin: the next PU in turn
    bool stopped_ = false;
};

}  // namespace setmpi
