// Ray_Tracer_SET (dissertation 5.4.3): a ray walks from slice to slice in the order it meets
// them, testing the object lists of the cells it crosses, and stops once the distance walked
// passes the nearest hit found ("dist" early exit).
#pragma once

#include <memory>
#include <mutex>

#include "common/accel/accel.h"
#include "common/set/extent_locator.h"
#include "common/set/bricks.h"
#include "common/set/extent_pieces.h"
#include "common/set/marks.h"
#include "common/set/ray_frame.h"
#include "common/set/structure.h"
#include "common/set/unmark.h"

namespace setmpi {

class SetTracer : public Accelerator {
public:
    SetTracer(const Scene& scene, const SetOptions& options);
    // Over the given primitives only; Insert adds more (5.9.1).
    SetTracer(const Scene& scene, const SetOptions& options,
              const std::vector<uint32_t>& initialIds);
    // The brick walk's indexes only, the slices deferred until a ray needs the slice walk
    // (a ray from far outside the scene, BrickIndex::margin): the same walk and hits, less
    // to build. The set-up of the distributed run's cached scheme.
    SetTracer(const Scene& scene, const SetOptions& options, SetStructure::DeferSlices);
    // The same with the bricks on `grid` (coarse or fine) whatever options.brickGrid says:
    // one candidate of the automatic choice, which two ranks can build at once (the cost
    // of each on the sample is SampledBrickCost, the choice PrefersFineGrid).
    SetTracer(const Scene& scene, const SetOptions& options, SetStructure::DeferSlices,
              BrickGrid grid);
    // Over bricks built elsewhere (by the AUs, from the same scene and options): the same
    // tracer as the one that built them, its slices deferred likewise. `locator`, if given,
    // is that tracer's Initial_List locator (over arrays it shares), which spares building it.
    SetTracer(const Scene& scene, const SetOptions& options, BrickIndex bricks,
              BrickGrid chosenGrid, std::unique_ptr<ExtentLocator> locator = nullptr);
    void Insert(const std::vector<uint32_t>& primIds);
    std::string Name() const override { return "set"; }
    Hit Intersect(const Ray& ray, TraceContext& ctx) const override;
    bool Occluded(const Ray& ray, TraceContext& ctx) const override;
    // Rays by packets (set/packets/walk.h, set/packets/tracer_packets.cpp) where TracesPackets.
    void IntersectMany(const Ray* rays, size_t n, TraceContext& ctx, Hit* hits) const override;
    void OccludedCoherent(const Ray* rays, size_t n, TraceContext& ctx,
                          bool* occluded) const override;
    // With the brick walk, cubical extents (marks test one ray at a time) and --packets on.
    bool TracesPackets() const override;
    size_t Bytes() const override;
    // The structure as it stands: with the brick walk its slices wait for the first ray that
    // needs them (SlicesBuilt). BuiltStructure builds them first, for what reads the slices.
    const SetStructure& Structure() const { return set_; }
    const SetStructure& BuiltStructure() const {
        EnsureSlices();
        return set_;
    }
    // Face records of the brick walk (0 with the slice walk).
    size_t BrickRecords() const { return bricks_.nRecords; }
    const BrickIndex& Bricks() const { return bricks_; }
    const ExtentLocator& Locator() const { return *locator_; }
    // The bytes the whole structure was built to keep within (--set-budget SIZE, or auto on a
    // scene of kLargeScenePieces pieces or more); 0: no bound.
    uint64_t BudgetBytes() const;
    // Which grid the bricks use (BrickGrid::kAuto resolved).
    BrickGrid ChosenBrickGrid() const { return chosenGrid_; }
    // The estimated cost of these bricks on a fixed sample of rays (the same on every rank).
    double SampledBrickCost() const;
    // --brick-grid auto: the fine grid only when the sample says it is clearly cheaper.
    static bool PrefersFineGrid(double coarseCost, double fineCost) {
        return fineCost < 0.85 * coarseCost;
    }

    // --brick-grid auto does not try the fine grid on scenes of this many pieces or more.
    static constexpr size_t kAutoSamplePieces = 300000;

private:
    // The bricks on `grid` (kCoarse or kFine), sized as --set-budget says.
    BrickIndex BuildBricks(const std::vector<ExtentPiece>& pieces, BrickGrid grid) const;
    // forcedGrid: kCoarse or kFine to build that grid only (kAuto: as the options say).
    void RebuildWalkIndexes(BrickGrid forcedGrid = BrickGrid::kAuto);
    // The marks and the Initial_List's locator, from the structure's extents.
    std::vector<ExtentPiece> BuildMarksAndLocator();
    // Builds deferred slices on the first ray that needs them (any thread).
    void EnsureSlices() const;
    // The estimated cost of the current bricks on a fixed sample of rays through the scene.
    double SampleBrickCost(const std::vector<ExtentPiece>& pieces) const;
    // Leaves in `best` the nearest hit (kAnyHit: any hit) in the ray's interval: the
    // Initial_List, then the brick walk or the slice walk (Ray_Tracer_SET) from tStart.
    template <bool kAnyHit>
    void Trace(const Ray& ray, TraceContext& ctx, Hit& best) const;
    // Both return true when kAnyHit and a hit was found; `test(id)` tests one object.
    // Up to kPacketRays rays: those the packet walk can take walk together, the others alone.
    // kAnyHit: any hit of each ray (a lane leaves the walk at its first).
    template <bool kAnyHit>
    void TracePacket(const Ray* rays, size_t n, TraceContext& ctx, Hit* hits) const;
    template <bool kAnyHit, typename Test>
    bool WalkSlices(const Ray& ray, TraceContext& ctx, const Hit& best, float tStart,
                    float tEnd, Test& test) const;
    template <bool kAnyHit, typename Test>
    bool WalkBricks(const SetRayFrame& frame, TraceContext& ctx, const Hit& best,
                    float tStart, float tEnd, Test& test) const;

    const Scene& scene_;
    SetStructure set_;
    mutable std::once_flag slicesOnce_;
    std::unique_ptr<ExtentLocator> locator_;
    BrickIndex bricks_;  // empty unless the walk is kBricks
    BrickGrid chosenGrid_ = BrickGrid::kCoarse;
    SetMarks marks_;
    UnmarkIndex unmark_;  // --repeat-check unmark with the slice walk; empty otherwise
};

}  // namespace setmpi
