// Whitted (1980) shading with the SPD conventions (docs/spd.md): Renderer::Shade.
#include <algorithm>
#include <cmath>

#include "common/geometry/leaving_point.h"
#include "common/geometry/primitives.h"
#include "common/render/render.h"
#include "common/geometry/shading_normal.h"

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

bool Renderer::LightRaysOf(const Vec3& p, const Vec3& ng, const Vec3& nLight, int32_t primId,
                           size_t first, size_t last, LightRays& out, RenderStats* stats) const {
    out.nRays = 0;
    for (size_t li = first; li < last; ++li) {
        const size_t j = li - first;
        out.rayOf[j] = -1;
        const Vec3 toLight = scene_.lights[li].position - p;
        const float dist = glm::length(toLight);
        if (!(dist > 0.0f)) continue;
        const Vec3 l = toLight / dist;
        const float nl = glm::dot(nLight, l);
        if (nl <= 0.0f) {  // the light is behind the surface: no shadow ray
            if (stats) ++stats->shadowsBehind;
            continue;
        }
        // Leave on the light's side of the surface.
        const Vec3 side = glm::dot(ng, l) > 0.0f ? ng : -ng;
        const Vec3 start = LeavingPoint(scene_, p, side, primId);
        if (!ShadowRay(start, li, out.shadows[out.nRays])) continue;
        out.toward[j] = l;
        out.cosine[j] = nl;
        out.rayOf[j] = int(out.nRays++);
    }
    return out.nRays > 0;
}

// Its own function, not inlined, so that the shadow-ray arrays below live only while the
// lights are shaded: a distributed PU copies a suspended tree's frames out and back in
// (src/pu/fiber.cpp), and Shade's frame stays small through the reflection and refraction
// recursion.
void Renderer::AddDirectLight(const SurfaceAt& s, const Vec3& toViewer, int32_t primId, Vec3& c,
                              TraceContext& ctx, RenderStats& stats, const LitPoint* lit) const {
    // The lights a few at a time: first the shadow rays of those in front of the surface,
    // asked together (Accelerator::OccludedMany: a distributed PU walks them in the same rounds
    // of messages), then each seen light's term, in light order as one by one. With `lit`
    // (TraceTileShadows traced and counted them: at most kLightBatch lights) only the terms.
    const Material& m = *s.m;
    const size_t nLights = scene_.lights.size();
    for (size_t first = 0; first < nLights; first += kLightBatch) {
        const size_t last = std::min(nLights, first + kLightBatch);
        LightRays own;
        bool ownBlocked[kLightBatch];
        const LightRays& rays = lit != nullptr ? lit->rays : own;
        const bool* blocked = lit != nullptr ? lit->blocked : ownBlocked;
        if (lit == nullptr && LightRaysOf(s.p, s.ng, s.nLight, primId, first, last, own, &stats)) {
            accel_.OccludedMany(own.shadows, own.nRays, ctx, ownBlocked);
            stats.shadow += ctx.counters;
            ctx.counters = TraceCounters{};
            for (size_t r = 0; r < own.nRays; ++r) stats.shadowBlocked += ownBlocked[r] ? 1 : 0;
        }
        for (size_t li = first; li < last; ++li) {
            const size_t j = li - first;
            if (rays.rayOf[j] < 0 || blocked[rays.rayOf[j]]) continue;
            const Vec3 l = rays.toward[j];
            const float nl = rays.cosine[j];
            const Vec3 reflected = 2.0f * glm::dot(s.nFacing, l) * s.nFacing - l;
            const float spec = m.ks > 0.0f
                                   ? std::pow(std::max(glm::dot(reflected, toViewer), 0.0f), m.shine)
                                   : 0.0f;
            c += (m.kd * nl * m.color + m.ks * spec * Vec3(1.0f)) * lightIntensity_[li];
        }
    }
}

Renderer::SurfaceAt Renderer::Surface(const Ray& ray, const Hit& hit) const {
    SurfaceAt s;
    const uint32_t id = uint32_t(hit.primId);
    const PrimRef& ref = scene_.prims[id];
    s.m = &scene_.materials[ref.material];
    s.p = ray.origin + hit.t * ray.dir;
    s.ng = GeometricNormal(scene_, id, s.p);  // outward, or the front face's
    s.front = glm::dot(s.ng, ray.dir) < 0.0f;
    s.ns = ShadingNormal(scene_, id, s.p, s.ng);
    s.transmitter = s.m->transmittance > 0.0f;
    // Shading faces the arriving ray (a back-face hit of a two-sided surface flips it). The
    // test of whether a light can be seen (no shadow ray when N.L <= 0) takes that normal too,
    // or with --shadow-normal outward a transmitter's outward normal also for hits from
    // inside. The facing normal reproduces the published SPD shadow-ray counts (mount 414,535
    // against 412,922; outward gives 363,338); see docs/spd.md.
    s.nFacing = s.front ? s.ns : -s.ns;
    s.nLight = (s.transmitter && options_.shadowNormal == ShadowNormal::kOutward) ? s.ns
                                                                                  : s.nFacing;
    return s;
}

Vec3 Renderer::Shade(const Ray& ray, const Hit& hit, int depth, float weight,
                     TraceContext& ctx, RenderStats& stats, const LitPoint* lit) const {
    if (!hit.Valid()) return scene_.background;
    const SurfaceAt s = lit != nullptr ? lit->surface : Surface(ray, hit);
    const Material& m = *s.m;
    const Vec3& p = s.p;
    const Vec3& ng = s.ng;
    const bool front = s.front;
    const bool transmitter = s.transmitter;
    const Vec3& nFacing = s.nFacing;
    const Vec3 toViewer = -ray.dir;
    Vec3 c = 0.1f * m.color;  // ambient
    AddDirectLight(s, toViewer, hit.primId, c, ctx, stats, lit);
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
