// Unmarking the extents (dissertation 8.8, --repeat-check unmark): in place of the mailbox, a
// ray that has tested an object deletes it from its own scratch copy (SC) of the slices'
// object lists, from every cell a face of the object's extent put it in, so the slice walk
// never meets it again; after the ray the deleted entries are copied back from the original
// lists (OC, the slices themselves). Each thread keeps its own scratch copy (in its
// TraceContext), so rays on different threads never see each other's deletions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/accel/accel.h"
#include "common/set/structure.h"

namespace setmpi {

class UnmarkIndex {
public:
    UnmarkIndex() = default;
    // Over the structure's built slices.
    explicit UnmarkIndex(const SetStructure& set);

    bool Empty() const { return set_ == nullptr; }
    // Where the lists of slice k of axis a start in the flat scratch copy.
    uint32_t Base(int axis, uint32_t k) const { return base_[axis][k]; }
    // Starts a ray: makes ctx's scratch copy from the originals the first time (or when the
    // context last served another structure) and forgets the last ray's deletions.
    void BeginRay(TraceContext& ctx) const;
    // Deletes object `id` from ctx's scratch copy, wherever the slices list it.
    void Unmark(uint32_t id, TraceContext& ctx) const;
    // Copies the deleted entries back from the originals: the scratch copy is the original
    // again, for the thread's next ray.
    void Restore(TraceContext& ctx) const;

    // The occurrence index (which entries hold each object) and the slices' offsets.
    size_t Bytes() const;
    // One thread's scratch copy.
    size_t ScratchBytes() const { return size_t(total_) * sizeof(uint32_t); }

    // A deleted entry of the scratch copy.
    static constexpr uint32_t kDeleted = UINT32_MAX;

private:
    const SetStructure* set_ = nullptr;
    // A number no other index has had (a rebuilt structure's index gets a new one), so a
    // context's scratch copy is remade when it copies something else.
    uint64_t serial_ = 0;
    std::vector<uint32_t> base_[3];
    uint32_t total_ = 0;
    // Per object id, its entries in the flat lists (CSR).
    std::vector<uint32_t> occStart_, occPos_;
};

}  // namespace setmpi
