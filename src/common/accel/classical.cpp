#include "common/accel/classical.h"

#include "common/geometry/primitives.h"

namespace setmpi {

Classical::Classical(const Scene& scene) : scene_(scene) {
    ids_.reserve(scene.NumPrims());
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        if (!(scene.prims[id].flags & kDegenerate)) ids_.push_back(id);
    }
}

Hit Classical::Intersect(const Ray& ray, TraceContext& ctx) const {
    Hit best;
    ++ctx.counters.rays;
    ctx.counters.attempted += ids_.size();
    for (uint32_t id : ids_) {
        float t;
        if (IntersectPrimitive(scene_, id, ray, t)) {
            ++ctx.counters.testHits;
            if (Closer(t, int32_t(id), best)) best = Hit{t, int32_t(id)};
        }
    }
    return best;
}

bool Classical::Occluded(const Ray& ray, TraceContext& ctx) const {
    ++ctx.counters.rays;
    for (uint32_t id : ids_) {
        float t;
        ++ctx.counters.attempted;
        if (IntersectPrimitive(scene_, id, ray, t)) {
            ++ctx.counters.testHits;
            return true;
        }
    }
    return false;
}

}  // namespace setmpi
