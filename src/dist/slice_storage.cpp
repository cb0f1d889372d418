#include "dist/slice_storage.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace setmpi {

SliceStorage::SliceStorage(StorageScheme scheme, int k, int nAus, const size_t slicesPerAxis[3])
    : scheme_(scheme), k_(k), nAus_(nAus) {
    if (nAus < 1 || k < 1) throw std::invalid_argument("SliceStorage: need k >= 1 and an AU");
    for (int a = 0; a < 3; ++a) {
        offset_[a] = total_;
        total_ += slicesPerAxis[a];
    }
    // t = ceil(N / m), at least 1: the first t slices on AU 0, the next t on AU 1, ...
    perAu_ = std::max<uint64_t>(1, (total_ + uint64_t(nAus) - 1) / uint64_t(nAus));
    // Slice g sits on (g k) mod m, which repeats after m / gcd(k, m) slices.
    period_ = uint64_t(nAus) / uint64_t(std::gcd(k, nAus));
}

std::vector<size_t> SliceStorage::SlicesPerAu() const {
    std::vector<size_t> count(size_t(nAus_), 0);
    if (scheme_ == StorageScheme::kConsecutive) {
        for (int a = 0; a < nAus_; ++a) {
            const uint64_t lo = std::min(total_, uint64_t(a) * perAu_);
            const uint64_t hi = std::min(total_, lo + perAu_);
            count[size_t(a)] = size_t(hi - lo);
        }
    } else {
        for (uint64_t g = 0; g < std::min(total_, period_); ++g) {
            // Slices g, g + period, g + 2 period, ... share a unit.
            count[size_t(AuOf(g))] += size_t((total_ - g + period_ - 1) / period_);
        }
    }
    return count;
}

int SliceStorage::UnitsUsed() const {
    const std::vector<size_t> c = SlicesPerAu();
    return int(std::count_if(c.begin(), c.end(), [](size_t n) { return n > 0; }));
}

std::string SliceStorage::Describe() const {
    std::string s = scheme_ == StorageScheme::kConsecutive
                        ? "consecutive"
                        : "interleaved, k = " + std::to_string(k_);
    s += " over " + std::to_string(nAus_) + " AUs (" + std::to_string(UnitsUsed()) + " used)";
    return s;
}

}  // namespace setmpi
