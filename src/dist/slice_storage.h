// Which auxiliary unit holds which slice (dissertation 8.3.5): the slices of the three axes in
// one sequence (x, then y, then z), stored consecutively (t by t per AU) or k-interleaved.
// AUs are numbered 0..m-1; interleaved, the slice after one stored on AU a goes to AU
// (a + k) mod m. (The dissertation's 1-based AP_((i+k) mod m + 1) skips units: with m = 4,
// k = 1 it uses two of them.) A k sharing a factor with m leaves units empty; that is allowed
// and reported (UnitsUsed).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/util/check.h"
#include "dist/dist_settings.h"

namespace setmpi {

class SliceStorage {
public:
    SliceStorage() = default;
    // Over `slicesPerAxis` slices on x, y and z, for `nAus` >= 1 units, k >= 1.
    SliceStorage(StorageScheme scheme, int k, int nAus, const size_t slicesPerAxis[3]);

    StorageScheme Scheme() const { return scheme_; }
    int K() const { return k_; }
    int NumAus() const { return nAus_; }
    size_t NumSlices() const { return total_; }
    // The position of slice `index` of `axis` in the sequence.
    uint64_t Global(int axis, uint32_t index) const { return offset_[axis] + index; }
    // The axis of slice g of the sequence, and its index on that axis.
    int AxisOf(uint64_t g) const { return g >= offset_[2] ? 2 : g >= offset_[1] ? 1 : 0; }
    uint32_t IndexOf(uint64_t g) const { return uint32_t(g - offset_[AxisOf(g)]); }
    // The unit holding slice g of the sequence.
    int AuOf(uint64_t g) const {
        DCHECK_LT(g, total_);
        const int au = scheme_ == StorageScheme::kConsecutive
                           ? int(g / perAu_)
                           : int((g % uint64_t(nAus_)) * uint64_t(k_) % uint64_t(nAus_));
        DCHECK_LT(au, nAus_);
        return au;
    }
    // Calls f(au) once for every unit holding a slice of [g0, g1] of the sequence.
    template <typename F>
    void ForEachAu(uint64_t g0, uint64_t g1, F&& f) const;
    // Slices held by each unit, and how many units hold any.
    std::vector<size_t> SlicesPerAu() const;
    int UnitsUsed() const;
    std::string Describe() const;  // "interleaved, k = 3 over 4 AUs (4 used)"

private:
    StorageScheme scheme_ = StorageScheme::kConsecutive;
    int k_ = 1, nAus_ = 1;
    uint64_t offset_[3] = {0, 0, 0};
    uint64_t total_ = 0;
    uint64_t perAu_ = 1;   // consecutive: t, the slices of one unit
    uint64_t period_ = 1;  // interleaved: the units a run of slices cycles through
};

template <typename F>
void SliceStorage::ForEachAu(uint64_t g0, uint64_t g1, F&& f) const {
    if (g1 < g0) return;
    if (scheme_ == StorageScheme::kConsecutive) {
        for (int a = AuOf(g0), last = AuOf(g1); a <= last; ++a) f(a);
        return;
    }
    // Interleaved: a run of `period_` slices meets every unit used, each once.
    const uint64_t n = std::min<uint64_t>(g1 - g0 + 1, period_);
    for (uint64_t g = g0; g < g0 + n; ++g) f(AuOf(g));
}

}  // namespace setmpi
