// A processor unit of the cached scheme (--scheme cached, the default): it keeps what the
// set-up sent it, SET's bricks as the single process builds them, and traces whole bands of
// the image with the single-process renderer (packets, and --threads, included), so its walk
// costs what the single process's costs and asks nobody for object lists. The host hands out
// bands of kTileSide grid rows on demand (the PU asks before it runs dry) and takes back
// each band's final intensities.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "common/accel/accel.h"
#include "common/render/render.h"
#include "dist/dist_settings.h"
#include "dist/messages.h"
#include "dist/rank_layout.h"
#include "dist/router.h"
#include "pu/pu_role.h"

namespace setmpi {

// Points k .. k + n - 1 of a band's buffers as a BandResults message's tail: field arrays, or
// runs of equal points where that is smaller (sets head.runs).
void PackBandPoints(const FrameBuffers& buffers, size_t k, uint32_t n, bool cost, BandResults& head,
                    std::vector<char>& tail);

class CachedPu {
public:
    CachedPu(Router& router, const RoleSettings& options, const Scene& scene,
             const FrameSpec& frame, const Accelerator& accel);
    void OnWork(const std::vector<char>& message);
    // Traces one band of the start rays it holds and sends its results; asks for more ahead.
    // Returns whether it did anything.
    bool Step();
    // What the renderer calls every few tiles of a band: the rank's message handling.
    void SetPoll(std::function<void()> poll) { renderer_.SetPoll(std::move(poll)); }
    const RenderStats& Stats() const { return stats_; }
    const PuCounters& Counters() const { return counters_; }
    // It asked the host for bands and holds none (the watchdog names the host then).
    bool WaitingForWork() const { return askedForWork_ && input_.empty(); }
    // Grid points in one band: the unit the host deals in this scheme.
    static uint32_t BandPoints(const FrameSpec& frame);

private:
    void AskForWork();

    Router& router_;
    const RoleSettings options_;
    FrameSpec frame_;
    Renderer renderer_;
    FrameBuffers buffers_;
    RenderStats stats_;
    PuCounters counters_;
    std::deque<WorkRange> input_;  // bands not traced yet
    uint32_t queued_ = 0;          // grid points in input_
    bool askedForWork_ = false;
    bool noMoreWork_ = false;
};

}  // namespace setmpi
