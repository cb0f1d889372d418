#include "app/set_exchange.h"

#include <chrono>
#include <vector>

#include "app/settings.h"
#include "comm/mpi_session.h"
#include "comm/node_shared.h"
#include "common/util/errors.h"
#include "dist/node_memory.h"
#include "common/util/check.h"
#include "common/util/byte_pack.h"
#include "dist/brick_transfer.h"
#include "dist/face_query.h"
#include "pu/cell_cache.h"

namespace setmpi {
namespace {

// The host's structure, cut: the part every rank gets, and each AU's faces.
std::vector<char> PackCommon(const SetDistribution& d) {
    BytePacker p;
    p.Put(d.box);
    p.Put(d.scale);
    for (int a = 0; a < 3; ++a) p.PutVector(d.positions[a]);
    p.PutVector(d.pieces);
    p.PutVector(d.extents);
    p.PutVector(d.unitBoxes);
    p.Put(d.facts.slices);
    p.Put(d.facts.duplicatesRemoved);
    p.Put(uint64_t(d.structureBytes));
    p.Put(d.buildSeconds);
    return p.bytes;
}

void UnpackCommon(const std::vector<char>& bytes, const DistributedOptions& dist, int nAus,
                  SetDistribution& d) {
    ByteReader r(bytes);
    d.box = r.Get<Aabb>();
    d.scale = r.Get<float>();
    for (int a = 0; a < 3; ++a) d.positions[a] = r.GetVector<float>();
    d.pieces = r.GetVector<ExtentPiece>();
    d.extents = r.GetVector<Aabb>();
    d.unitBoxes = r.GetVector<Aabb>();
    r.GetArray(d.facts.slices, 3);
    d.facts.duplicatesRemoved = r.Get<uint64_t>();
    d.structureBytes = size_t(r.Get<uint64_t>());
    d.buildSeconds = r.Get<double>();
    const size_t counts[3] = {d.positions[0].size(), d.positions[1].size(), d.positions[2].size()};
    d.storage = SliceStorage(dist.storage, dist.k, nAus, counts);
    d.facesPerAu.assign(size_t(nAus), {});
}

// Each AU's bytes (`mine`; other ranks give none) on every rank, in AU order: gathered on
// the host, then broadcast.
std::vector<std::vector<char>> FromEveryAu(const RankLayout& layout, const std::vector<char>& mine) {
    const std::vector<std::vector<char>> all = GatherBytes(mine, 0);
    BytePacker p;
    if (!all.empty()) {  // the host
        for (int au : layout.aus) p.PutVector(all[size_t(au)]);
    }
    BroadcastBytes(p.bytes, 0);
    ByteReader r(p.bytes);
    std::vector<std::vector<char>> out;
    for (size_t unit = 0; unit < layout.aus.size(); ++unit) out.push_back(r.GetVector<char>());
    return out;
}

}  // namespace

SetDistribution ShareStructure(const Scene& scene, const Options& options,
                               const RankLayout& layout, int rank) {
    const int nAus = int(layout.aus.size());
    // The first AU builds what every rank needs (the slice positions, extents and their
    // pieces; 8.3.1 has the host build all of SET and send it out), and each AU then cuts its
    // own share of the faces from the pieces, all AUs at once.
    const int builder = layout.aus.front();
    SetDistribution parts;
    std::vector<char> common;
    if (rank == builder) {
        parts = DistributeSet(scene, options.accel.set, options.dist, nAus);
        common = PackCommon(parts);
    }
    BroadcastBytes(common, builder);
    if (rank != builder) UnpackCommon(common, options.dist, nAus, parts);
    common.clear();
    const int unit = layout.auIndex[size_t(rank)];
    BytePacker mine;
    if (unit >= 0) mine.Put(CutUnitShare(parts, unit));
    // Every PU walks toward the units' boxes.
    for (const std::vector<char>& box : FromEveryAu(layout, mine.bytes)) {
        parts.unitBoxes.push_back(ByteReader(box).Get<Aabb>());
    }
    return parts;
}

namespace {

// The ranks that build the cached scheme's bricks. With --brick-grid auto the first AU builds
// the coarse grid and a second rank (the next AU, else the first PU) the fine one, at once;
// each samples its own, and the cheaper is kept: the single process's choice (it builds both
// in turn), made in about half the time.
struct Builders {
    int coarse = -1, fine = -1;  // fine = -1: one builder, of options' grid
};

Builders ChooseBuilders(const RankLayout& layout, BrickGrid grid) {
    Builders b;
    b.coarse = layout.aus.front();
    if (grid != BrickGrid::kAuto) return b;
    if (layout.aus.size() > 1) {
        b.fine = layout.aus[1];
    } else {
        for (int pu : layout.pus) {
            if (pu != b.coarse) {
                b.fine = pu;
                break;
            }
        }
    }
    return b;
}

// The parts of the cached scheme's shared arrays, in order.
enum SharedPart : size_t { kSharedStart, kSharedBlocks, kSharedPieces, kSharedBins, kSharedIds };

}  // namespace

CachedSetup ShareBricks(const Scene& scene, const Options& options, const RankLayout& layout,
                        int rank) {
    using Clock = std::chrono::steady_clock;
    const SetOptions& set = options.accel.set;
    const Builders builders = ChooseBuilders(layout, set.brickGrid);
    const bool traces = (layout.roles[size_t(rank)] & kRolePu) != 0;
    CachedSetup setup;
    std::vector<char> cost;  // a builder's sampled cost, for the choice
    const auto t0 = Clock::now();
    if (rank == builders.coarse || rank == builders.fine) {
        if (builders.fine < 0) {
            setup.tracer = std::make_unique<SetTracer>(scene, set, SetStructure::DeferSlices{});
        } else {
            const BrickGrid grid = rank == builders.coarse ? BrickGrid::kCoarse : BrickGrid::kFine;
            setup.tracer =
                std::make_unique<SetTracer>(scene, set, SetStructure::DeferSlices{}, grid);
            BytePacker p;
            p.Put(setup.tracer->SampledBrickCost());
            cost = std::move(p.bytes);
        }
    }
    // Which builder's bricks every rank gets.
    int winner = builders.coarse;
    if (builders.fine >= 0) {
        const std::vector<std::vector<char>> costs = GatherBytes(cost, 0);
        std::vector<char> choice;
        if (rank == 0) {
            const double coarse = ByteReader(costs[size_t(builders.coarse)]).Get<double>();
            const double fine = ByteReader(costs[size_t(builders.fine)]).Get<double>();
            BytePacker p;
            p.Put(int32_t(SetTracer::PrefersFineGrid(coarse, fine) ? builders.fine
                                                                   : builders.coarse));
            choice = std::move(p.bytes);
        }
        BroadcastBytes(choice, 0);
        winner = ByteReader(choice).Get<int32_t>();
    }
    // The winner's index and locator without their arrays to every rank; the arrays into
    // memory each machine's ranks share (one copy a machine, the winner's too).
    std::vector<char> bytes;
    if (rank == winner) {
        setup.buildSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
        setup.structureBytes = setup.tracer->Bytes();
        BytePacker p;
        p.Put(uint64_t(setup.structureBytes));
        p.Put(setup.buildSeconds);
        p.Put(uint64_t(setup.tracer->BrickRecords()));
        p.Put(uint64_t(setup.tracer->ChosenBrickGrid() == BrickGrid::kFine));
        p.PutVector(PackBrickLayout(setup.tracer->Bricks(), setup.tracer->ChosenBrickGrid()));
        p.Put(setup.tracer->Locator().GetLayout());
        bytes = std::move(p.bytes);
    }
    BroadcastBytes(bytes, winner);
    ByteReader r(bytes);
    setup.structureBytes = size_t(r.Get<uint64_t>());
    setup.buildSeconds = r.Get<double>();
    const uint64_t records = r.Get<uint64_t>(), fine = r.Get<uint64_t>();
    setup.facts.extra = {{"set_brick_records", records}, {"set_brick_grid_fine", fine}};
    BrickGrid grid = BrickGrid::kCoarse;
    size_t nStart = 0, nBlocks = 0;
    BrickIndex index = UnpackBrickLayout(r.GetVector<char>(), grid, nStart, nBlocks);
    const ExtentLocator::Layout located = r.Get<ExtentLocator::Layout>();
    // The parts in SharedPart's order; only the winner has their bytes.
    std::vector<NodeSharedBytes::Part> parts = {{nullptr, nStart * sizeof(uint32_t)},
                                                {nullptr, nBlocks * sizeof(FaceBlock)},
                                                {nullptr, located.nPieces * sizeof(ExtentPiece)},
                                                {nullptr, located.nBinStart * sizeof(uint32_t)},
                                                {nullptr, located.nIds * sizeof(uint32_t)}};
    if (rank == winner) {
        const BrickIndex& bricks = setup.tracer->Bricks();
        const ExtentLocator& locator = setup.tracer->Locator();
        parts[kSharedStart].data = bricks.StartData();
        parts[kSharedBlocks].data = bricks.BlockData();
        parts[kSharedPieces].data = locator.PiecesData();
        parts[kSharedBins].data = locator.BinStartData();
        parts[kSharedIds].data = locator.IdsData();
    }
    setup.arrays = std::make_unique<NodeSharedBytes>(parts, winner);
    setup.tracer.reset();
    const NodeSharedBytes& shared = *setup.arrays;
    const auto* start = reinterpret_cast<const uint32_t*>(shared.Data(kSharedStart));
    if (nStart > 0) {
        // The offsets end where the blocks do: the shared copy is whole.
        CHECK_EQ(size_t(start[nStart - 1]), nBlocks);
    }
    if (traces) {
        index.ShareExternal(start, nStart,
                            reinterpret_cast<const FaceBlock*>(shared.Data(kSharedBlocks)),
                            nBlocks);
        auto locator = std::make_unique<ExtentLocator>(
            located, reinterpret_cast<const ExtentPiece*>(shared.Data(kSharedPieces)),
            reinterpret_cast<const uint32_t*>(shared.Data(kSharedBins)),
            reinterpret_cast<const uint32_t*>(shared.Data(kSharedIds)));
        setup.tracer =
            std::make_unique<SetTracer>(scene, set, std::move(index), grid, std::move(locator));
    }
    return setup;
}

void CheckAuShares(const RankLayout& layout, const DistributedOptions& dist, uint64_t auBytes,
                   int rank) {
    BytePacker mine;
    mine.Put(auBytes);
    const std::vector<std::vector<char>> all = GatherBytes(mine.bytes, 0);
    std::vector<char> verdict;
    if (rank == 0) {
        std::vector<uint64_t> byRank;
        for (const auto& a : all) byRank.push_back(ByteReader(a).Get<uint64_t>());
        const std::string why = AuShareRefusal(layout, dist, byRank);
        verdict.assign(why.begin(), why.end());
    }
    BroadcastBytes(verdict, 0);
    if (!verdict.empty()) throw UsageError(std::string(verdict.begin(), verdict.end()));
}

void ShareUnitLayouts(const RankLayout& layout, RankRoles& roles) {
    std::vector<char> mine;
    if (roles.store) mine = PackLayout(LayoutOf(*roles.store));
    std::vector<UnitLayout> layouts;
    for (const std::vector<char>& bytes : FromEveryAu(layout, mine)) {
        layouts.push_back(UnpackLayout(bytes));
    }
    if (roles.pu) roles.pu->SetUnitLayouts(std::move(layouts));
}

}  // namespace setmpi
