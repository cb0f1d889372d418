// The Initial_List of 5.8.2: the objects whose extent contains a point, for rays that start
// inside extents (eye rays from a camera inside a cube, and every reflected, refracted and
// shadow ray).
#pragma once

#include <cstdint>
#include <vector>

#include "common/geometry/geometry.h"
#include "common/set/extent_pieces.h"
#include "common/set/marks.h"
#include "common/set/structure.h"

namespace setmpi {

// Finds the objects whose extent contains a point: the Initial_List of 5.8.2 for rays that
// start inside extents (eye rays from a camera inside a cube, and every reflected, refracted
// and shadow ray). A uniform grid of bins over the structure's box, each listing the objects
// whose extent overlaps it; a lookup returns only the objects that contain the point.
class ExtentLocator {
public:
    // Over the given extent pieces (an object may have several).
    ExtentLocator(std::vector<ExtentPiece> pieces, const Aabb& box);
    // The grid without its arrays: with them, what another process needs to read the same
    // locator (the cached scheme's PUs read one copy per machine).
    struct Layout {
        Aabb box;
        uint32_t n[3];
        Vec3 inv;
        uint64_t nPieces, nBinStart, nIds;
    };
    Layout GetLayout() const;
    // Over arrays the caller keeps alive and unchanged while the locator is read: those of a
    // locator with this layout (PiecesData, BinStartData, IdsData).
    ExtentLocator(const Layout& layout, const ExtentPiece* pieces, const uint32_t* binStart,
                  const uint32_t* ids);
    ExtentLocator(const ExtentLocator&) = delete;
    ExtentLocator& operator=(const ExtentLocator&) = delete;

    size_t NumPieces() const { return nPieces_; }
    const ExtentPiece* PiecesData() const { return pieces_; }
    const uint32_t* BinStartData() const { return binStart_; }
    const uint32_t* IdsData() const { return ids_; }
    // Calls f(id) for every object whose extent, grown by `tolerance`, contains p.
    template <typename F>
    void ForEachContaining(const Vec3& p, float tolerance, F&& f) const;
    // What it reads, its arrays' bytes included wherever they are.
    size_t Bytes() const {
        return (nBinStart_ + nIds_) * sizeof(uint32_t) + nPieces_ * sizeof(ExtentPiece);
    }

private:
    Aabb box_;
    uint32_t n_[3] = {1, 1, 1};
    Vec3 inv_{1.0f};
    // The arrays it reads: its own (below) or external ones.
    const ExtentPiece* pieces_ = nullptr;
    const uint32_t* binStart_ = nullptr;
    const uint32_t* ids_ = nullptr;  // indices into pieces_, bin by bin
    size_t nPieces_ = 0, nBinStart_ = 0, nIds_ = 0;
    std::vector<ExtentPiece> ownPieces_;
    std::vector<uint32_t> ownBinStart_, ownIds_;
};

template <typename F>
void ExtentLocator::ForEachContaining(const Vec3& p, float tol, F&& f) const {
    // Bins overlapping the tolerance box around p; an object in several of them is reported
    // once by the caller's mailbox.
    uint32_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        if (p[a] + tol < box_.lo[a] || p[a] - tol > box_.hi[a]) return;
        lo[a] = CellGrid::ClampedFloor((p[a] - tol - box_.lo[a]) * inv_[a], n_[a] - 1);
        hi[a] = CellGrid::ClampedFloor((p[a] + tol - box_.lo[a]) * inv_[a], n_[a] - 1);
    }
    for (uint32_t z = lo[2]; z <= hi[2]; ++z) {
        for (uint32_t y = lo[1]; y <= hi[1]; ++y) {
            for (uint32_t x = lo[0]; x <= hi[0]; ++x) {
                const size_t bin = (size_t(z) * n_[1] + y) * n_[0] + x;
                for (uint32_t k = binStart_[bin]; k < binStart_[bin + 1]; ++k) {
                    const ExtentPiece& piece = pieces_[ids_[k]];
                    const uint32_t id = piece.id;
                    const Aabb& b = piece.box;
                    if (lo[0] != hi[0] || lo[1] != hi[1] || lo[2] != hi[2]) {
                        // An extent in several looked-up bins is reported from the first of
                        // them only (the reference-bin rule), so it counts once.
                        const uint32_t here[3] = {x, y, z};
                        bool first = true;
                        for (int a = 0; a < 3 && first; ++a) {
                            const uint32_t b0 = CellGrid::ClampedFloor(
                                (b.lo[a] - box_.lo[a]) * inv_[a], n_[a] - 1);
                            first = here[a] == std::max(lo[a], b0);
                        }
                        if (!first) continue;
                    }
                    if (p.x >= b.lo.x - tol && p.x <= b.hi.x + tol && p.y >= b.lo.y - tol &&
                        p.y <= b.hi.y + tol && p.z >= b.lo.z - tol && p.z <= b.hi.z + tol) {
                        f(id);
                    }
                }
            }
        }
    }
}


}  // namespace setmpi
