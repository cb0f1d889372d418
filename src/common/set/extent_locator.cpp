#include "common/set/extent_locator.h"

#include <algorithm>
#include <cmath>

namespace setmpi {

ExtentLocator::ExtentLocator(std::vector<ExtentPiece> pieces, const Aabb& box)
    : box_(box), ownPieces_(std::move(pieces)) {
    // Bins of about the typical (median) extent's size, so a dense cluster in a wide box (a
    // sphereflake on a ground polygon) does not crowd a few bins; but at least as large as one
    // bin per piece over the box, and at most kMaxBins in all, nor on large scenes more
    // than kBinsPerPiece a piece (memory: small extents spread sparsely over a large box
    // would take tens of bins each, at 4 bytes a bin).
    const size_t nObjects = ownPieces_.size();
    const Vec3 e = glm::max(box.Extent(), Vec3(1e-30f));
    const double volume = double(e.x) * e.y * e.z;
    std::vector<float> sizes;
    sizes.reserve(nObjects);
    for (const ExtentPiece& p : ownPieces_) {
        const Vec3 x = p.box.Extent();
        sizes.push_back(std::max(std::max(x.x, x.y), x.z));
    }
    double side = std::cbrt(volume / double(std::max<size_t>(nObjects, 1)));
    if (!sizes.empty()) {
        std::nth_element(sizes.begin(), sizes.begin() + long(sizes.size() / 2), sizes.end());
        const double median = double(sizes[sizes.size() / 2]);
        constexpr double kMaxBins = 1 << 21, kBinsPerPiece = 8;
        const double maxBins = nObjects >= kLargeScenePieces
                                   ? std::min(kMaxBins, kBinsPerPiece * double(nObjects))
                                   : kMaxBins;
        side = std::max(std::min(side, 2.0 * median), std::cbrt(volume / maxBins));
    }
    for (int a = 0; a < 3; ++a) {
        n_[a] = uint32_t(std::clamp(std::ceil(double(e[a]) / side), 1.0, 1024.0));
        inv_[a] = float(n_[a]) / e[a];
    }
    const size_t nBins = size_t(n_[0]) * n_[1] * n_[2];
    ownBinStart_.assign(nBins + 1, 0);
    auto binRange = [&](const Aabb& b, uint32_t lo[3], uint32_t hi[3]) {
        for (int a = 0; a < 3; ++a) {
            lo[a] = CellGrid::ClampedFloor((b.lo[a] - box_.lo[a]) * inv_[a], n_[a] - 1);
            hi[a] = CellGrid::ClampedFloor((b.hi[a] - box_.lo[a]) * inv_[a], n_[a] - 1);
        }
    };
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<uint32_t> fill;
        if (pass == 1) {
            for (size_t i = 0; i < nBins; ++i) ownBinStart_[i + 1] += ownBinStart_[i];
            ownIds_.assign(ownBinStart_[nBins], 0);
            fill.assign(ownBinStart_.begin(), ownBinStart_.end() - 1);
        }
        for (uint32_t k = 0; k < ownPieces_.size(); ++k) {
            uint32_t lo[3], hi[3];
            binRange(ownPieces_[k].box, lo, hi);
            for (uint32_t z = lo[2]; z <= hi[2]; ++z) {
                for (uint32_t y = lo[1]; y <= hi[1]; ++y) {
                    for (uint32_t x = lo[0]; x <= hi[0]; ++x) {
                        const size_t bin = (size_t(z) * n_[1] + y) * n_[0] + x;
                        if (pass == 0) {
                            ++ownBinStart_[bin + 1];
                        } else {
                            ownIds_[fill[bin]++] = k;
                        }
                    }
                }
            }
        }
    }
    pieces_ = ownPieces_.data();
    binStart_ = ownBinStart_.data();
    ids_ = ownIds_.data();
    nPieces_ = ownPieces_.size();
    nBinStart_ = ownBinStart_.size();
    nIds_ = ownIds_.size();
}

ExtentLocator::Layout ExtentLocator::GetLayout() const {
    return Layout{box_, {n_[0], n_[1], n_[2]}, inv_, nPieces_, nBinStart_, nIds_};
}

ExtentLocator::ExtentLocator(const Layout& layout, const ExtentPiece* pieces,
                             const uint32_t* binStart, const uint32_t* ids)
    : box_(layout.box), n_{layout.n[0], layout.n[1], layout.n[2]}, inv_(layout.inv),
      pieces_(pieces), binStart_(binStart), ids_(ids), nPieces_(layout.nPieces),
      nBinStart_(layout.nBinStart), nIds_(layout.nIds) {}

}  // namespace setmpi
