#include "common/set/extent_locator.h"

#include <algorithm>
#include <cmath>

namespace setmpi {

ExtentLocator::ExtentLocator(std::vector<ExtentPiece> pieces, const Aabb& box)
    : pieces_(std::move(pieces)), box_(box) {
    // Bins of about the typical (median) extent's size, so a dense cluster in a wide box (a
    // sphereflake on a ground polygon) does not crowd a few bins; but at least as large as one
    // bin per piece over the box, and at most kMaxBins in all, nor on large scenes more
    // than kBinsPerPiece a piece (memory: small extents spread sparsely over a large box
    // would take tens of bins each, at 4 bytes a bin).
    const size_t nObjects = pieces_.size();
    const Vec3 e = glm::max(box.Extent(), Vec3(1e-30f));
    const double volume = double(e.x) * e.y * e.z;
    std::vector<float> sizes;
    sizes.reserve(nObjects);
    for (const ExtentPiece& p : pieces_) {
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
    binStart_.assign(nBins + 1, 0);
    auto binRange = [&](const Aabb& b, uint32_t lo[3], uint32_t hi[3]) {
        for (int a = 0; a < 3; ++a) {
            lo[a] = CellGrid::ClampedFloor((b.lo[a] - box_.lo[a]) * inv_[a], n_[a] - 1);
            hi[a] = CellGrid::ClampedFloor((b.hi[a] - box_.lo[a]) * inv_[a], n_[a] - 1);
        }
    };
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<uint32_t> fill;
        if (pass == 1) {
            for (size_t i = 0; i < nBins; ++i) binStart_[i + 1] += binStart_[i];
            ids_.assign(binStart_[nBins], 0);
            fill.assign(binStart_.begin(), binStart_.end() - 1);
        }
        for (uint32_t k = 0; k < pieces_.size(); ++k) {
            uint32_t lo[3], hi[3];
            binRange(pieces_[k].box, lo, hi);
            for (uint32_t z = lo[2]; z <= hi[2]; ++z) {
                for (uint32_t y = lo[1]; y <= hi[1]; ++y) {
                    for (uint32_t x = lo[0]; x <= hi[0]; ++x) {
                        const size_t bin = (size_t(z) * n_[1] + y) * n_[0] + x;
                        if (pass == 0) {
                            ++binStart_[bin + 1];
                        } else {
                            ids_[fill[bin]++] = k;
                        }
                    }
                }
            }
        }
    }
}

}  // namespace setmpi
