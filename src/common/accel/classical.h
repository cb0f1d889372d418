// The classical ray tracer: every ray against every primitive. The reference that every
// accelerator is tested against (interface.md: same routines, same id, same t).
#pragma once

#include "common/accel/accel.h"

namespace setmpi {

class Classical : public Accelerator {
public:
    explicit Classical(const Scene& scene);
    std::string Name() const override { return "classical"; }
    Hit Intersect(const Ray& ray, TraceContext& ctx) const override;
    bool Occluded(const Ray& ray, TraceContext& ctx) const override;
    size_t Bytes() const override { return ids_.size() * sizeof(uint32_t); }

private:
    const Scene& scene_;
    std::vector<uint32_t> ids_;  // the non-degenerate primitives, in id order
};

}  // namespace setmpi
