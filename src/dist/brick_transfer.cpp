#include "dist/brick_transfer.h"

#include <stdexcept>
#include <type_traits>

#include "common/util/byte_pack.h"

namespace setmpi {

static_assert(std::is_trivially_copyable_v<BoxGrid>);
static_assert(std::is_trivially_copyable_v<BrickIndex::Fine>);

std::vector<char> PackBricks(const BrickIndex& b, BrickGrid chosenGrid) {
    BytePacker p;
    p.PutVector(PackBrickLayout(b, chosenGrid));
    p.PutArray(b.StartData(), b.NumStart());
    p.PutArray(b.BlockData(), b.NumBlocks());
    return p.bytes;
}

BrickIndex UnpackBricks(const std::vector<char>& bytes, BrickGrid& chosenGrid) {
    ByteReader r(bytes);
    size_t nStart = 0, nBlocks = 0;
    BrickIndex b = UnpackBrickLayout(r.GetVector<char>(), chosenGrid, nStart, nBlocks);
    b.start.resize(nStart);
    r.GetArray(b.start.data(), nStart);
    b.blocks.resize(nBlocks);
    r.GetArray(b.blocks.data(), nBlocks);
    if (!r.AtEnd()) throw std::runtime_error("packed bricks: bytes left over");
    // The walk reads start[k]..start[k+1] into blocks: the offsets must stay inside.
    if (!b.start.empty() && size_t(b.start.back()) != b.blocks.size()) {
        throw std::runtime_error("packed bricks: offsets do not match the blocks");
    }
    return b;
}

std::vector<char> PackBrickLayout(const BrickIndex& b, BrickGrid chosenGrid) {
    BytePacker p;
    p.Put(uint32_t(chosenGrid));
    p.Put(b.coarse);
    p.PutVector(b.fine);
    p.Put(uint64_t(b.NumStart()));
    p.Put(uint64_t(b.NumBlocks()));
    p.Put(uint64_t(b.nRecords));
    p.Put(b.margin);
    p.Put(b.facesPerFineBox);
    return p.bytes;
}

BrickIndex UnpackBrickLayout(const std::vector<char>& bytes, BrickGrid& chosenGrid,
                             size_t& nStart, size_t& nBlocks) {
    ByteReader r(bytes);
    BrickIndex b;
    chosenGrid = BrickGrid(r.Get<uint32_t>());
    b.coarse = r.Get<BoxGrid>();
    b.fine = r.GetVector<BrickIndex::Fine>();
    nStart = size_t(r.Get<uint64_t>());
    nBlocks = size_t(r.Get<uint64_t>());
    b.nRecords = size_t(r.Get<uint64_t>());
    b.margin = r.Get<float>();
    b.facesPerFineBox = r.Get<float>();
    if (!r.AtEnd()) throw std::runtime_error("packed brick layout: bytes left over");
    return b;
}

}  // namespace setmpi
