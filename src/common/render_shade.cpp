// Whitted (1980) shading with the SPD conventions (docs/spd.md): Renderer::Shade.
#include <algorithm>
#include <cmath>

#include "leaving_point.h"
#include "primitives.h"
#include "render.h"
#include "shading_normal.h"

namespace setmpi {

bool Renderer::ShadowRay(const Vec3& start, size_t li, Ray& shadow) const {
    const Vec3 toLight = scene_.lights[li].position - start;
    const float dist = glm::length(toLight);
    if (!(dist > 0.0f)) return false;
    shadow = Ray{start, toLight / dist, Interval{0.0f, dist}, true};
    return true;
}

bool Renderer::LightSeen(const Vec3& start, size_t li, TraceContext& ctx,
                         RenderStats& stats) const {
    Ray shadow;
    if (!ShadowRay(start, li, shadow)) return false;
    const bool blocked = accel_.Occluded(shadow, ctx);
    stats.shadow += ctx.counters;
    ctx.counters = TraceCounters{};
    if (blocked) ++stats.shadowBlocked;
    return !blocked;
}

Vec3 Renderer::TraceSecondaryRay(const Ray& ray, int depth, float weight, TraceContext& ctx,
                                 RenderStats& stats, bool refracted) const {
    ++(refracted ? stats.refracted : stats.reflected);
    const Hit hit = accel_.Intersect(ray, ctx);
    stats.secondary += ctx.counters;
    ctx.counters = TraceCounters{};
    if (hit.Valid()) ++stats.secondaryHit;
    return Shade(ray, hit, depth, weight, ctx, stats);
}

// Its own function, not inlined, so that the shadow-ray arrays below live only while the
// lights are shaded: a distributed PU copies a suspended tree's frames out and back in
// (src/pu/fiber.cpp), and Shade's frame stays small through the reflection and refraction
// recursion.
void Renderer::AddDirectLight(const Vec3& p, const Vec3& ng, const Vec3& nFacing,
                              const Vec3& nLight, const Vec3& toViewer, const Material& m,
                              int32_t primId, Vec3& c, TraceContext& ctx,
                              RenderStats& stats) const {
    // The lights a few at a time: first the shadow rays of those in front of the surface,
    // asked together (Accelerator::OccludedMany: a distributed PU walks them in the same rounds
    // of messages), then each seen light's term, in light order as one by one.
    constexpr size_t kLightBatch = 8;
    const size_t nLights = scene_.lights.size();
    for (size_t first = 0; first < nLights; first += kLightBatch) {
        const size_t last = std::min(nLights, first + kLightBatch);
        Vec3 toward[kLightBatch];
        float cosine[kLightBatch];
        int rayOf[kLightBatch];  // the light's shadow ray, or -1: none
        Ray shadows[kLightBatch];
        bool blocked[kLightBatch];
        size_t nRays = 0;
        for (size_t li = first; li < last; ++li) {
            const size_t j = li - first;
            rayOf[j] = -1;
            const Vec3 toLight = scene_.lights[li].position - p;
            const float dist = glm::length(toLight);
            if (!(dist > 0.0f)) continue;
            const Vec3 l = toLight / dist;
            const float nl = glm::dot(nLight, l);
            if (nl <= 0.0f) {  // the light is behind the surface: no shadow ray
                ++stats.shadowsBehind;
                continue;
            }
            // Leave on the light's side of the surface.
            const Vec3 side = glm::dot(ng, l) > 0.0f ? ng : -ng;
            const Vec3 start = LeavingPoint(scene_, p, side, primId);
            if (!ShadowRay(start, li, shadows[nRays])) continue;
            toward[j] = l;
            cosine[j] = nl;
            rayOf[j] = int(nRays++);
        }
        if (nRays > 0) {
            accel_.OccludedMany(shadows, nRays, ctx, blocked);
            stats.shadow += ctx.counters;
            ctx.counters = TraceCounters{};
            for (size_t r = 0; r < nRays; ++r) stats.shadowBlocked += blocked[r] ? 1 : 0;
        }
        for (size_t li = first; li < last; ++li) {
            const size_t j = li - first;
            if (rayOf[j] < 0 || blocked[rayOf[j]]) continue;
            const Vec3 l = toward[j];
            const float nl = cosine[j];
            const Vec3 reflected = 2.0f * glm::dot(nFacing, l) * nFacing - l;
            const float spec = m.ks > 0.0f
                                   ? std::pow(std::max(glm::dot(reflected, toViewer), 0.0f), m.shine)
                                   : 0.0f;
            c += (m.kd * nl * m.color + m.ks * spec * Vec3(1.0f)) * lightIntensity_[li];
        }
    }
}

Vec3 Renderer::Shade(const Ray& ray, const Hit& hit, int depth, float weight,
                     TraceContext& ctx, RenderStats& stats) const {
    if (!hit.Valid()) return scene_.background;
    const uint32_t id = uint32_t(hit.primId);
    const PrimRef& ref = scene_.prims[id];
    const Material& m = scene_.materials[ref.material];
    const Vec3 p = ray.origin + hit.t * ray.dir;
    const Vec3 ng = GeometricNormal(scene_, id, p);  // outward, or the front face's
    const bool front = glm::dot(ng, ray.dir) < 0.0f;
    const Vec3 ns = ShadingNormal(scene_, id, p, ng);
    const bool transmitter = m.transmittance > 0.0f;
    // Shading faces the arriving ray (a back-face hit of a two-sided surface flips it). The
    // test of whether a light can be seen (no shadow ray when N.L <= 0) takes that normal too,
    // or with --shadow-normal outward a transmitter's outward normal also for hits from
    // inside. The facing normal reproduces the published SPD shadow-ray counts (mount 414,535
    // against 412,922; outward gives 363,338); see docs/spd.md.
    const Vec3 nFacing = front ? ns : -ns;
    const Vec3 nLight = (transmitter && options_.shadowNormal == ShadowNormal::kOutward) ? ns
                                                                                        : nFacing;
    const Vec3 toViewer = -ray.dir;
    Vec3 c = 0.1f * m.color;  // ambient
    AddDirectLight(p, ng, nFacing, nLight, toViewer, m, hit.primId, c, ctx, stats);
    if (depth >= options_.maxDepth) return c;
    // A branch whose weight in the pixel falls below --cutoff is not spawned (adaptive tree
    // depth; never with --spd).
    auto spawn = [&](float childWeight) {
        if (options_.cutoff > 0.0f && childWeight < options_.cutoff) {
            ++stats.cutoffSaved;
            return false;
        }
        return true;
    };
    // Reflection off specular surfaces and transmitters (transmitters reflect too).
    if ((m.ks > 0.0f || transmitter) && spawn(weight * m.ks)) {
        // With a smooth shading normal the mirror direction can dip below the geometric
        // surface, where it would hit the patch it leaves from behind (the teapot is
        // two-sided): reflect about the geometric normal there.
        const Vec3 ngFacing = front ? ng : -ng;
        Vec3 r = glm::normalize(ray.dir - 2.0f * glm::dot(ray.dir, nFacing) * nFacing);
        if (glm::dot(r, ngFacing) <= 0.0f) {
            r = glm::normalize(ray.dir - 2.0f * glm::dot(ray.dir, ngFacing) * ngFacing);
        }
        const Ray reflectedRay{LeavingPoint(scene_, p, front ? ng : -ng, hit.primId), r,
                               Interval{0.0f, kInf}};
        c += m.ks * TraceSecondaryRay(reflectedRay, depth + 1, weight * m.ks, ctx, stats, false);
    }
    // Refraction by Snell's law: index 1/ior entering through the front, ior leaving; on
    // total internal reflection only the reflection ray above.
    if (transmitter && spawn(weight * m.transmittance)) {
        const float eta = front ? 1.0f / m.ior : m.ior;
        const float cosi = -glm::dot(ray.dir, nFacing);
        const float k = 1.0f - eta * eta * (1.0f - cosi * cosi);
        if (k >= 0.0f) {
            const Vec3 t = glm::normalize(eta * ray.dir + (eta * cosi - std::sqrt(k)) * nFacing);
            const Ray refracted{LeavingPoint(scene_, p, front ? -ng : ng, hit.primId), t,
                                Interval{0.0f, kInf}};
            c += m.transmittance *
                 TraceSecondaryRay(refracted, depth + 1, weight * m.transmittance, ctx, stats, true);
        }
    }
    return c;
}

}  // namespace setmpi
