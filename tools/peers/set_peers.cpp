// set_peers: our tracers against a well-known BVH kernel (Embree 3) on the same primary rays
// (issue 6, section 5). One thread throughout. Prints, per scene, the configuration, the build
// seconds, the rate of each tracer (the least time of --runs repeats), the ratios to Embree and
// a self-check of every hit map against brute force (or SET where brute force is cut short),
// then one JSON line with everything.
//
// Embree is fed by our own scene loader. Two Embree scenes are built from it:
//   embree        Embree's own triangle and sphere tests (RTC_GEOMETRY_TYPE_TRIANGLE and
//                 SPHERE_POINT), with an intersect filter that drops the back faces our
//                 one-sided primitives do not count as hits; polygons of more than 3 vertices,
//                 cones and inside-visible or two-sided spheres are user geometry calling our
//                 IntersectPrimitive. What a user would pick: its hit t may differ from ours in
//                 the last bits, and grazing rays on shared edges may pick the other triangle.
//   embree-user   every primitive user geometry calling IntersectPrimitive: Embree's BVH with
//                 our intersection routines, so its hit map must equal brute force exactly
//                 (ties on equal t go to the lower id, as in interface.md).
#include <embree3/rtcore.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/factory/accel_factory.h"
#include "common/render/camera.h"
#include "common/util/errors.h"
#include "common/geometry/primitives.h"
#include "common/scene/setup.h"
#include "set_git_commit.h"

namespace setmpi {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct PeerOptions {
    std::vector<std::string> scenes;
    int width = 512, height = 512;
    int runs = 3;
    int bruteRuns = 1;
    double bruteSeconds = 120.0;  // brute force stops after the row that passes this
    bool brute = true;
    bool embreeUser = true;
};

[[noreturn]] void Usage(const std::string& why) {
    throw UsageError(why +
                     "\nusage: set_peers [--res WxH] [--runs N] [--brute-runs N] "
                     "[--brute-seconds S] [--no-brute] [--no-embree-user] SCENE.nff...");
}

PeerOptions ParseArgs(int argc, char** argv) {
    PeerOptions o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) Usage(a + " expects a value");
            return argv[++i];
        };
        auto positive = [&](const std::string& v) {
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            if (*end != '\0' || n < 1) Usage(a + " expects a positive integer, got '" + v + "'");
            return int(n);
        };
        if (a == "--res") {
            const std::string v = value();
            if (std::sscanf(v.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 1 ||
                o.height < 1) {
                Usage("--res expects WxH, got '" + v + "'");
            }
        } else if (a == "--runs") {
            o.runs = positive(value());
        } else if (a == "--brute-runs") {
            o.bruteRuns = positive(value());
        } else if (a == "--brute-seconds") {
            const std::string v = value();
            char* end = nullptr;
            o.bruteSeconds = std::strtod(v.c_str(), &end);
            if (*end != '\0' || !(o.bruteSeconds > 0)) {
                Usage("--brute-seconds expects a positive number, got '" + v + "'");
            }
        } else if (a == "--no-brute") {
            o.brute = false;
        } else if (a == "--no-embree-user") {
            o.embreeUser = false;
        } else if (a == "--help" || a == "-h") {
            Usage("set_peers: Embree 3 against SET, octree and brute force, one thread");
        } else if (!a.empty() && a[0] == '-') {
            Usage("unknown option " + a);
        } else {
            o.scenes.push_back(a);
        }
    }
    if (o.scenes.empty()) Usage("no scene given");
    return o;
}

// What one tracer gives for the image: the hit of each ray, row-major from the top-left.
struct HitMap {
    std::vector<int32_t> ids;
    std::vector<float> t;
    size_t nTraced = 0;  // rays traced (a prefix of whole rows; all of them unless cut short)
};

struct TracerResult {
    std::string name;
    double buildSeconds = 0.0;
    std::vector<double> traceSeconds;  // one per run
    HitMap hits;
    bool complete = true;
    double Best() const { return *std::min_element(traceSeconds.begin(), traceSeconds.end()); }
    double Mrays() const { return double(hits.nTraced) / Best() * 1e-6; }
};

// ---------------------------------------------------------------------------------------------
// Embree

void EmbreeError(void*, RTCError code, const char* str) {
    std::fprintf(stderr, "set_peers: embree error %d: %s\n", int(code), str ? str : "");
}

// What the callbacks of one Embree geometry need: the scene and our id of each of its
// primitives.
struct GeomData {
    const Scene* scene = nullptr;
    std::vector<uint32_t> ids;
};

// Drops the back faces of one-sided primitives (Embree's own tests count both sides).
void FrontFaceFilter(const RTCFilterFunctionNArguments* args) {
    const GeomData& g = *static_cast<const GeomData*>(args->geometryUserPtr);
    for (unsigned k = 0; k < args->N; ++k) {
        if (args->valid[k] != -1) continue;
        const uint32_t id = g.ids[RTCHitN_primID(args->hit, args->N, k)];
        const PrimRef& p = g.scene->prims[id];
        if (p.flags & kTwoSided) continue;
        const Vec3 dir(RTCRayN_dir_x(args->ray, args->N, k), RTCRayN_dir_y(args->ray, args->N, k),
                       RTCRayN_dir_z(args->ray, args->N, k));
        bool front;
        if (p.kind == PrimKind::kSphere) {
            const Vec3 org(RTCRayN_org_x(args->ray, args->N, k),
                           RTCRayN_org_y(args->ray, args->N, k),
                           RTCRayN_org_z(args->ray, args->N, k));
            const float t = RTCRayN_tfar(args->ray, args->N, k);
            const Vec3 point = org + t * dir;
            front = glm::dot(point - g.scene->spheres[p.index].center, dir) < 0.0f;
        } else {
            const Triangle& tri = g.scene->triangles[p.index];
            front = glm::dot(glm::cross(tri.v1 - tri.v0, tri.v2 - tri.v0), dir) < 0.0f;
        }
        const bool insideVisible = (p.flags & kInsideVisible) != 0;
        if (front == insideVisible) args->valid[k] = 0;
    }
}

void UserBounds(const RTCBoundsFunctionArguments* args) {
    const GeomData& g = *static_cast<const GeomData*>(args->geometryUserPtr);
    const Aabb& b = g.scene->primBounds[g.ids[args->primID]];
    args->bounds_o->lower_x = b.lo.x;
    args->bounds_o->lower_y = b.lo.y;
    args->bounds_o->lower_z = b.lo.z;
    args->bounds_o->upper_x = b.hi.x;
    args->bounds_o->upper_y = b.hi.y;
    args->bounds_o->upper_z = b.hi.z;
}

// Maps Embree's (geomID, primID) back to our primitive id.
struct IdMap {
    std::vector<const GeomData*> geoms;  // indexed by geomID
    int32_t Id(unsigned geomID, unsigned primID) const {
        return int32_t(geoms[geomID]->ids[primID]);
    }
};

struct UserContext {
    RTCIntersectContext base;  // first: Embree hands the callbacks a pointer to it
    const IdMap* map = nullptr;
};

// Our IntersectPrimitive on Embree's rays (one, or each valid lane of a packet from
// rtcIntersect16); equal t goes to the lower id, as in Closer().
void UserIntersect(const RTCIntersectFunctionNArguments* args) {
    const GeomData& g = *static_cast<const GeomData*>(args->geometryUserPtr);
    const uint32_t id = g.ids[args->primID];
    const unsigned n = args->N;
    RTCRayN* rays = RTCRayHitN_RayN(args->rayhit, n);
    RTCHitN* hits = RTCRayHitN_HitN(args->rayhit, n);
    for (unsigned k = 0; k < n; ++k) {
        if (args->valid[k] != -1) continue;
        Ray ray;
        ray.origin = Vec3(RTCRayN_org_x(rays, n, k), RTCRayN_org_y(rays, n, k),
                          RTCRayN_org_z(rays, n, k));
        ray.dir = Vec3(RTCRayN_dir_x(rays, n, k), RTCRayN_dir_y(rays, n, k),
                       RTCRayN_dir_z(rays, n, k));
        const float tfar = RTCRayN_tfar(rays, n, k);
        ray.t = Interval{RTCRayN_tnear(rays, n, k), tfar};
        float t;
        if (!IntersectPrimitive(*g.scene, id, ray, t)) continue;
        const unsigned hitGeom = RTCHitN_geomID(hits, n, k);
        if (t == tfar && hitGeom != RTC_INVALID_GEOMETRY_ID) {
            const auto* ctx = reinterpret_cast<const UserContext*>(args->context);
            if (ctx->map->Id(hitGeom, RTCHitN_primID(hits, n, k)) < int32_t(id)) continue;
        }
        RTCRayN_tfar(rays, n, k) = t;
        RTCHitN_geomID(hits, n, k) = args->geomID;
        RTCHitN_primID(hits, n, k) = args->primID;
        RTCHitN_u(hits, n, k) = RTCHitN_v(hits, n, k) = 0.0f;
        RTCHitN_Ng_x(hits, n, k) = RTCHitN_Ng_y(hits, n, k) = 0.0f;
        RTCHitN_Ng_z(hits, n, k) = 1.0f;
        RTCHitN_instID(hits, n, k, 0) = args->context->instID[0];
    }
}

// An Embree scene built from ours; `allUser`: every primitive through IntersectPrimitive.
class EmbreeScene {
public:
    EmbreeScene(RTCDevice device, const Scene& scene, bool allUser) {
        rtc_ = rtcNewScene(device);
        rtcSetSceneBuildQuality(rtc_, RTC_BUILD_QUALITY_HIGH);
        std::vector<uint32_t> triangles, spheres, user;
        for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
            const PrimRef& p = scene.prims[id];
            if (p.flags & kDegenerate) continue;
            if (allUser) {
                user.push_back(id);
            } else if (p.kind == PrimKind::kTriangle) {
                triangles.push_back(id);
            } else if (p.kind == PrimKind::kSphere && !(p.flags & (kTwoSided | kInsideVisible))) {
                spheres.push_back(id);
            } else {
                user.push_back(id);
            }
        }
        counts_ = {triangles.size(), spheres.size(), user.size()};
        if (!triangles.empty()) {
            RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
            auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
                geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                3 * triangles.size()));
            auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
                geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                triangles.size()));
            for (size_t k = 0; k < triangles.size(); ++k) {
                const Triangle& tri = scene.triangles[scene.prims[triangles[k]].index];
                const Vec3 vs[3] = {tri.v0, tri.v1, tri.v2};
                for (int c = 0; c < 3; ++c) {
                    std::memcpy(v + 9 * k + 3 * c, &vs[c], 3 * sizeof(float));
                    ix[3 * k + c] = unsigned(3 * k + c);
                }
            }
            Attach(geom, scene, std::move(triangles), true);
        }
        if (!spheres.empty()) {
            RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
            auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
                geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float),
                spheres.size()));
            for (size_t k = 0; k < spheres.size(); ++k) {
                const Sphere& s = scene.spheres[scene.prims[spheres[k]].index];
                v[4 * k + 0] = s.center.x;
                v[4 * k + 1] = s.center.y;
                v[4 * k + 2] = s.center.z;
                v[4 * k + 3] = s.radius;
            }
            Attach(geom, scene, std::move(spheres), true);
        }
        if (!user.empty()) {
            RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
            rtcSetGeometryUserPrimitiveCount(geom, unsigned(user.size()));
            rtcSetGeometryBoundsFunction(geom, UserBounds, nullptr);
            rtcSetGeometryIntersectFunction(geom, UserIntersect);
            Attach(geom, scene, std::move(user), false);
        }
        rtcCommitScene(rtc_);
    }
    ~EmbreeScene() { rtcReleaseScene(rtc_); }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    Hit Intersect(const Ray& ray) const {
        UserContext ctx;
        rtcInitIntersectContext(&ctx.base);
        ctx.map = &map_;
        RTCRayHit rh;
        rh.ray.org_x = ray.origin.x;
        rh.ray.org_y = ray.origin.y;
        rh.ray.org_z = ray.origin.z;
        rh.ray.dir_x = ray.dir.x;
        rh.ray.dir_y = ray.dir.y;
        rh.ray.dir_z = ray.dir.z;
        rh.ray.tnear = ray.t.min;
        rh.ray.tfar = ray.t.max;
        rh.ray.time = 0.0f;
        rh.ray.mask = ~0u;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(rtc_, &ctx.base, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return Hit{};
        return Hit{rh.ray.tfar, map_.Id(rh.hit.geomID, rh.hit.primID)};
    }
    // Up to 16 rays at once (rtcIntersect16; the lanes past n invalid).
    void Intersect16(const Ray* rays, size_t n, Hit* out) const {
        UserContext ctx;
        rtcInitIntersectContext(&ctx.base);
        ctx.map = &map_;
        alignas(64) int valid[16];
        alignas(64) RTCRayHit16 rh;
        for (size_t k = 0; k < 16; ++k) {
            const Ray& ray = rays[k < n ? k : 0];
            valid[k] = k < n ? -1 : 0;
            rh.ray.org_x[k] = ray.origin.x;
            rh.ray.org_y[k] = ray.origin.y;
            rh.ray.org_z[k] = ray.origin.z;
            rh.ray.dir_x[k] = ray.dir.x;
            rh.ray.dir_y[k] = ray.dir.y;
            rh.ray.dir_z[k] = ray.dir.z;
            rh.ray.tnear[k] = ray.t.min;
            rh.ray.tfar[k] = ray.t.max;
            rh.ray.time[k] = 0.0f;
            rh.ray.mask[k] = ~0u;
            rh.ray.id[k] = unsigned(k);
            rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, rtc_, &ctx.base, &rh);
        for (size_t k = 0; k < n; ++k) {
            out[k] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID
                         ? Hit{}
                         : Hit{rh.ray.tfar[k], map_.Id(rh.hit.geomID[k], rh.hit.primID[k])};
        }
    }
    // Primitives by how Embree tests them: its triangle test, its sphere test, ours.
    const std::vector<size_t>& Counts() const { return counts_; }

private:
    void Attach(RTCGeometry geom, const Scene& scene, std::vector<uint32_t> ids, bool filter) {
        auto data = std::make_unique<GeomData>();
        data->scene = &scene;
        data->ids = std::move(ids);
        rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
        rtcSetGeometryUserData(geom, data.get());
        if (filter) rtcSetGeometryIntersectFilterFunction(geom, FrontFaceFilter);
        rtcCommitGeometry(geom);
        const unsigned geomID = rtcAttachGeometry(rtc_, geom);
        rtcReleaseGeometry(geom);
        if (map_.geoms.size() <= geomID) map_.geoms.resize(geomID + 1, nullptr);
        map_.geoms[geomID] = data.get();
        data_.push_back(std::move(data));
    }

    RTCScene rtc_ = nullptr;
    std::vector<std::unique_ptr<GeomData>> data_;
    IdMap map_;
    std::vector<size_t> counts_;
};

// ---------------------------------------------------------------------------------------------
// Tracing and comparing

// Traces all rays (or whole rows until `maxSeconds`), `runs` times; the hits of the last run.
template <typename TraceFn>
void TraceAll(const std::vector<Ray>& rays, int width, int runs, double maxSeconds,
              TraceFn trace, TracerResult& r) {
    r.hits.ids.assign(rays.size(), -1);
    r.hits.t.assign(rays.size(), kInf);
    for (int run = 0; run < runs; ++run) {
        const auto t0 = Clock::now();
        size_t k = 0;
        for (; k < rays.size(); ++k) {
            const Hit h = trace(rays[k]);
            r.hits.ids[k] = h.primId;
            r.hits.t[k] = h.Valid() ? h.t : kInf;
            if ((k + 1) % size_t(width) == 0 && k + 1 < rays.size() && Since(t0) > maxSeconds) {
                ++k;
                r.complete = false;
                break;
            }
        }
        r.traceSeconds.push_back(Since(t0));
        r.hits.nTraced = k;
        if (!r.complete) break;  // cut short: one run is all it gets
    }
}

// The rays by tiles of 4 x 4 pixels (the renderer's packets), each tile's rays handed to
// trace(rays, n, hits) at once.
template <typename TileFn>
void TraceTiles(const std::vector<Ray>& rays, int width, int runs, TileFn trace,
                TracerResult& r) {
    const int height = int(rays.size() / size_t(width));
    r.hits.ids.assign(rays.size(), -1);
    r.hits.t.assign(rays.size(), kInf);
    for (int run = 0; run < runs; ++run) {
        const auto t0 = Clock::now();
        Ray tile[16];
        Hit hits[16];
        size_t at[16];
        for (int j0 = 0; j0 < height; j0 += 4) {
            for (int i0 = 0; i0 < width; i0 += 4) {
                size_t n = 0;
                for (int j = j0; j < std::min(height, j0 + 4); ++j) {
                    for (int i = i0; i < std::min(width, i0 + 4); ++i) {
                        at[n] = size_t(j) * size_t(width) + size_t(i);
                        tile[n] = rays[at[n]];
                        ++n;
                    }
                }
                trace(tile, n, hits);
                for (size_t q = 0; q < n; ++q) {
                    r.hits.ids[at[q]] = hits[q].primId;
                    r.hits.t[at[q]] = hits[q].Valid() ? hits[q].t : kInf;
                }
            }
        }
        r.traceSeconds.push_back(Since(t0));
        r.hits.nTraced = rays.size();
    }
}

struct Agreement {
    size_t compared = 0;
    size_t identical = 0;  // same id and bit-equal t
    size_t sameId = 0;
    double maxRelT = 0.0;  // over the rays whose ids agree
    // Rays whose ids differ, by why: both hit within a relative 1e-4 of the same t (a shared
    // edge or vertex, a tie); the ray grazes one of the two surfaces (|cos| < 0.05); one of the
    // two found nothing (a crack: a ray through a shared edge slipping between the neighbours of
    // a test that is not watertight); or none of these.
    size_t ties = 0, grazing = 0, cracks = 0, other = 0;
    std::vector<size_t> otherRays;  // the first few of the "other" kind, for a look
    double Fraction() const { return compared ? double(identical) / double(compared) : 0.0; }
    double IdFraction() const { return compared ? double(sameId) / double(compared) : 0.0; }
};

Agreement Compare(const Scene& scene, const std::vector<Ray>& rays, const HitMap& a,
                  const HitMap& ref) {
    Agreement g;
    g.compared = std::min(a.nTraced, ref.nTraced);
    auto grazes = [&](int32_t id, float t, const Ray& ray) {
        if (id < 0) return false;
        const Vec3 n = GeometricNormal(scene, uint32_t(id), ray.origin + t * ray.dir);
        return std::abs(glm::dot(glm::normalize(n), ray.dir)) < 0.05f;
    };
    for (size_t k = 0; k < g.compared; ++k) {
        if (a.ids[k] != ref.ids[k]) {
            if (a.ids[k] >= 0 && ref.ids[k] >= 0 &&
                std::abs(double(a.t[k]) - double(ref.t[k])) <= 1e-4 * std::abs(double(ref.t[k]))) {
                ++g.ties;
            } else if (grazes(a.ids[k], a.t[k], rays[k]) || grazes(ref.ids[k], ref.t[k], rays[k])) {
                ++g.grazing;
            } else if (a.ids[k] < 0 || ref.ids[k] < 0) {
                ++g.cracks;
            } else {
                ++g.other;
                if (g.otherRays.size() < 3) g.otherRays.push_back(k);
            }
            continue;
        }
        ++g.sameId;
        if (a.t[k] == ref.t[k]) {
            ++g.identical;
        } else if (ref.ids[k] >= 0) {
            g.maxRelT = std::max(g.maxRelT, std::abs(double(a.t[k]) - double(ref.t[k])) /
                                                std::abs(double(ref.t[k])));
        }
    }
    return g;
}

std::string Fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

std::string Sci(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2e", v);
    return buf;
}

std::string JsonString(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}

std::string JsonNumber(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

int Run(int argc, char** argv) {
    const PeerOptions po = ParseArgs(argc, argv);
    RTCDevice device = rtcNewDevice("threads=1");
    if (!device) throw RuntimeFailure("rtcNewDevice(\"threads=1\") failed");
    rtcSetDeviceErrorFunction(device, EmbreeError, nullptr);
    const bool culling = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_BACKFACE_CULLING_ENABLED);
    const bool filters =
        rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED);
    if (!filters) throw RuntimeFailure("this Embree was built without filter functions");

    std::printf("set_peers %s (%s, %s): Embree %s, one thread, %dx%d primary rays through pixel "
                "centres, least of %d runs (brute force: %d run(s), cut after %.0f s)\n",
                SET_VERSION, SET_GIT_COMMIT, SET_BUILD_TYPE, RTC_VERSION_STRING, po.width,
                po.height, po.runs, po.bruteRuns, po.bruteSeconds);
    std::printf("embree: build quality high, rtcIntersect1 (embree16: rtcIntersect16 on tiles of 4 x 4 "
                "pixels, as set-packets), device \"threads=1\", back-face culling compiled %s\n",
                culling ? "in" : "out");

    std::ostringstream json;
    json << "{\"embree\":" << JsonString(RTC_VERSION_STRING) << ",\"width\":" << po.width
         << ",\"height\":" << po.height << ",\"runs\":" << po.runs
         << ",\"brute_runs\":" << po.bruteRuns << ",\"brute_seconds\":" << po.bruteSeconds
         << ",\"scenes\":[";

    for (size_t si = 0; si < po.scenes.size(); ++si) {
        SceneSettings options;
        options.scenePath = po.scenes[si];
        options.width = po.width;
        options.height = po.height;
        const PreparedScene prepared = PrepareScene(options);
        const Scene& scene = prepared.scene;
        const Camera camera(scene.camera, scene.origin);
        std::vector<Ray> rays;
        rays.reserve(size_t(po.width) * size_t(po.height));
        for (int j = 0; j < po.height; ++j) {
            for (int i = 0; i < po.width; ++i) {
                rays.push_back(camera.PixelRay(i, j, po.width, po.height));
            }
        }

        std::vector<TracerResult> results;
        std::vector<size_t> embreeCounts;
        auto runEmbree = [&](const char* name, bool allUser) {
            TracerResult r;
            r.name = name;
            const auto t0 = Clock::now();
            EmbreeScene es(device, scene, allUser);
            r.buildSeconds = Since(t0);
            if (!allUser) embreeCounts = es.Counts();
            TraceAll(rays, po.width, po.runs, kInf,
                     [&](const Ray& ray) { return es.Intersect(ray); }, r);
            results.push_back(std::move(r));
        };
        auto runOurs = [&](const char* name, AccelKind kind, int runs, double maxSeconds) {
            TracerResult r;
            r.name = name;
            AccelSettings o;
            o.kind = kind;
            StructureFacts facts;
            const auto t0 = Clock::now();
            const std::unique_ptr<Accelerator> accel = MakeAccelerator(scene, o, facts);
            r.buildSeconds = Since(t0);
            TraceContext ctx(scene.NumPrims());
            TraceAll(rays, po.width, runs, maxSeconds,
                     [&](const Ray& ray) { return accel->Intersect(ray, ctx); }, r);
            results.push_back(std::move(r));
        };
        // Like for like: single rays against rtcIntersect1, packets of 4 x 4 pixels against
        // rtcIntersect16 over the same tiles.
        auto runPackets = [&]() {
            TracerResult e;
            e.name = "embree16";
            const auto t0 = Clock::now();
            EmbreeScene es(device, scene, false);
            e.buildSeconds = Since(t0);
            TraceTiles(rays, po.width, po.runs,
                       [&](const Ray* r, size_t n, Hit* h) { es.Intersect16(r, n, h); }, e);
            results.push_back(std::move(e));
            TracerResult p;
            p.name = "set-packets";
            AccelSettings o;
            StructureFacts facts;
            const auto t1 = Clock::now();
            const std::unique_ptr<Accelerator> accel = MakeAccelerator(scene, o, facts);
            p.buildSeconds = Since(t1);
            TraceContext ctx(scene.NumPrims());
            TraceTiles(rays, po.width, po.runs,
                       [&](const Ray* r, size_t n, Hit* h) { accel->IntersectMany(r, n, ctx, h); },
                       p);
            results.push_back(std::move(p));
        };
        runEmbree("embree", false);
        if (po.embreeUser) runEmbree("embree-user", true);
        runOurs("set", AccelKind::kSet, po.runs, kInf);
        const size_t setIndex = results.size() - 1;
        runPackets();
        runOurs("octree", AccelKind::kOctree, po.runs, kInf);
        if (po.brute) runOurs("brute", AccelKind::kClassical, po.bruteRuns, po.bruteSeconds);

        const TracerResult* brute = po.brute ? &results.back() : nullptr;
        const TracerResult& set = results[setIndex];
        const TracerResult& embree = results[0];
        size_t hits = 0;
        for (int32_t id : set.hits.ids) hits += id >= 0;

        std::printf("\n%s: %zu primitives (%zu spheres, %zu triangles, %zu polygons, %zu cones, "
                    "%zu degenerate), %zu rays, %zu hit\n",
                    options.scenePath.c_str(), scene.NumPrims(), scene.spheres.size(),
                    scene.triangles.size(), scene.polygons.size(), scene.cones.size(),
                    scene.nDegenerate, rays.size(), hits);
        std::printf("  embree tests: %zu with its triangle test, %zu with its sphere test, %zu "
                    "as user geometry\n",
                    embreeCounts[0], embreeCounts[1], embreeCounts[2]);
        if (brute && !brute->complete) {
            std::printf("  brute force cut short after %zu of %zu rays (%zu rows)\n",
                        brute->hits.nTraced, rays.size(), brute->hits.nTraced / size_t(po.width));
        }
        std::printf("  %-12s %9s %9s %9s %9s %10s %10s\n", "tracer", "build s", "trace s",
                    "Mrays/s", "x embree", "=brute", "=set");
        std::vector<std::string> notes;
        json << (si ? "," : "") << "{\"scene\":" << JsonString(options.scenePath)
             << ",\"prims\":" << scene.NumPrims() << ",\"rays\":" << rays.size()
             << ",\"hits\":" << hits << ",\"embree_native_triangles\":" << embreeCounts[0]
             << ",\"embree_native_spheres\":" << embreeCounts[1]
             << ",\"embree_user\":" << embreeCounts[2] << ",\"tracers\":[";
        for (size_t ri = 0; ri < results.size(); ++ri) {
            const TracerResult& r = results[ri];
            const double ratio = r.Mrays() / embree.Mrays();
            const Agreement vsBrute =
                brute ? Compare(scene, rays, r.hits, brute->hits) : Agreement{};
            const Agreement vsSet = Compare(scene, rays, r.hits, set.hits);
            std::printf("  %-12s %9.4f %9.4f %9.3f %9.3f %10s %10s%s\n", r.name.c_str(),
                        r.buildSeconds, r.Best(), r.Mrays(), ratio,
                        brute ? (Fixed(100.0 * vsBrute.Fraction(), 3) + "%").c_str() : "-",
                        (Fixed(100.0 * vsSet.Fraction(), 3) + "%").c_str(),
                        r.complete ? "" : "  (cut short)");
            // Against brute force where it traced everything, else against SET (exact against
            // brute force on the rows it did trace).
            const bool byBrute = brute && brute->complete;
            const Agreement& g = byBrute ? vsBrute : vsSet;
            if (g.identical != g.compared) {
                std::ostringstream n;
                n << "    " << r.name << " against " << (byBrute ? "brute" : "set") << ": "
                  << g.compared - g.identical << " of " << g.compared
                  << " rays differ; ids agree on "
                  << Fixed(100.0 * g.IdFraction(), 4) << "%, largest relative t difference there "
                  << Sci(g.maxRelT);
                if (g.sameId != g.compared) {
                    n << "; " << g.compared - g.sameId << " ids differ: " << g.ties
                      << " ties (t within 1e-4), " << g.grazing << " grazing, " << g.cracks
                      << " cracks (one of the two misses), " << g.other << " other";
                }
                for (size_t k : g.otherRays) {
                    const HitMap& ref = byBrute ? brute->hits : set.hits;
                    n << "\n      other at pixel (" << k % size_t(po.width) << ", "
                      << k / size_t(po.width) << "): " << r.name << " id " << r.hits.ids[k]
                      << " t " << r.hits.t[k] << ", reference id " << ref.ids[k] << " t "
                      << ref.t[k];
                }
                notes.push_back(n.str());
            }
            json << (ri ? "," : "") << "{\"name\":" << JsonString(r.name)
                 << ",\"build_s\":" << JsonNumber(r.buildSeconds) << ",\"trace_s\":[";
            for (size_t k = 0; k < r.traceSeconds.size(); ++k) {
                json << (k ? "," : "") << JsonNumber(r.traceSeconds[k]);
            }
            json << "],\"rays_traced\":" << r.hits.nTraced
                 << ",\"complete\":" << (r.complete ? "true" : "false")
                 << ",\"mrays\":" << JsonNumber(r.Mrays())
                 << ",\"ratio_to_embree\":" << JsonNumber(ratio);
            auto jsonAgreement = [&](const char* key, const Agreement& g) {
                json << ",\"" << key << "\":{\"compared\":" << g.compared
                     << ",\"identical\":" << g.identical << ",\"same_id\":" << g.sameId
                     << ",\"max_rel_t\":" << JsonNumber(g.maxRelT) << ",\"ties\":" << g.ties
                     << ",\"grazing\":" << g.grazing << ",\"cracks\":" << g.cracks
                     << ",\"other\":" << g.other << "}";
            };
            if (brute) jsonAgreement("vs_brute", vsBrute);
            jsonAgreement("vs_set", vsSet);
            json << "}";
        }
        json << "]}";
        std::printf("  (=brute, =set: rays with the same primitive id and bit-equal t)\n");
        for (const std::string& n : notes) std::printf("%s\n", n.c_str());
        std::fflush(stdout);
    }
    json << "]}";
    rtcReleaseDevice(device);
    std::printf("\nJSON %s\n", json.str().c_str());
    return 0;
}

}  // namespace
}  // namespace setmpi

int main(int argc, char** argv) {
    try {
        return setmpi::Run(argc, argv);
    } catch (const setmpi::UsageError& e) {
        std::fprintf(stderr, "set_peers: %s\n", e.what());
        return 2;
    } catch (const setmpi::InputError& e) {
        std::fprintf(stderr, "set_peers: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "set_peers: fatal: %s\n", e.what());
        return 1;
    }
}
