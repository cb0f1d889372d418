#include "common/render/render.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "common/util/interrupt.h"
#include "common/geometry/primitives.h"
#include "common/geometry/leaving_point.h"
#include "common/geometry/shading_normal.h"

namespace setmpi {
namespace {

// How often a band's tracer calls the poll (SetPoll): every 32 tiles of 4 x 4 points, or
// every 128 points traced alone, far more work than a poll (an MPI_Iprobe) costs.
constexpr int kPollTiles = 32, kPollPoints = 128;

}  // namespace

RenderStats& RenderStats::operator+=(const RenderStats& o) {
    eye += o.eye;
    shadow += o.shadow;
    secondary += o.secondary;
    primaryHit += o.primaryHit;
    shadowBlocked += o.shadowBlocked;
    secondaryHit += o.secondaryHit;
    reflected += o.reflected;
    refracted += o.refracted;
    shadowsBehind += o.shadowsBehind;
    cutoffSaved += o.cutoffSaved;
    adaptiveSaved += o.adaptiveSaved;
    return *this;
}

TraceCounters RenderStats::Total() const {
    TraceCounters t = eye;
    t += shadow;
    t += secondary;
    return t;
}

void FrameBuffers::Resize(int w, int h, bool withCost) { ResizeBand(w, 0, h, withCost); }

void FrameBuffers::ResizeBand(int w, int row0, int rows, bool withCost) {
    gridWidth = w;
    gridHeight = rows;
    firstPoint = size_t(row0) * size_t(w);
    const size_t n = size_t(w) * size_t(rows);
    ids.assign(n, -1);
    t.assign(n, kInf);
    cosine.assign(n, 0.0f);
    color.assign(n, Vec3(0.0f));
    cost.assign(withCost ? n : 0, Vec3(0.0f));
}

Renderer::Renderer(const Scene& scene, const Accelerator& accel, const RenderSettings& options,
                   const FrameSpec& frame)
    : scene_(scene),
      accel_(accel),
      options_(options),
      frame_(frame),
      camera_(scene.camera, scene.origin) {
    // Lights without a colour share a total intensity as the SPD documents suggest:
    // sqrt(n) / (2 n) each for n lights; a colour in the file is the intensity itself.
    const size_t n = scene.lights.size();
    const float share = n ? float(std::sqrt(double(n)) / (2.0 * double(n))) : 0.0f;
    for (const Light& l : scene.lights) {
        lightIntensity_.push_back(l.hasColor ? l.color : Vec3(share));
    }
}

Ray Renderer::GridRay(int i, int j) const {
    const int w = frame_.width, h = frame_.height;
    if (frame_.fov == FovConvention::kCenters && h > 1) {
        // NFF.TXT's literal wording: the angle spans the centres of the top and bottom pixel
        // rows, h - 1 pixels apart. The outer pixels are the image's own pixels in both grids,
        // so with --spd the corner rays reach half a pixel beyond +-angle/2 and each pixel's four
        // corners surround its centre ray. (One row has no angle between centres: edges.)
        const double span = double(h - 1);
        if (!frame_.corners) return camera_.ThroughImagePoint(i + 0.5, j + 0.5, w, h, span);
        return camera_.ThroughImagePoint(i, j, w, h, span);
    }
    if (!frame_.corners) return camera_.PixelRay(i, j, w, h);
    return camera_.CornerRay(i, j, w, h);
}

namespace {

// A reproducible uniform number in [0, 1) from a pixel index and a stream: the same rays for
// every accelerator and every rank layout.
double HashUniform(uint64_t k, uint64_t stream) {
    uint64_t x = k * 0x9E3779B97F4A7C15ull + stream * 0xBF58476D1CE4E5B9ull + 1;
    x ^= x >> 30;
    x *= 0xBF58476D1CE4E5B9ull;
    x ^= x >> 27;
    x *= 0x94D049BB133111EBull;
    x ^= x >> 31;
    return double(x >> 11) * 0x1.0p-53;
}

}  // namespace

bool Renderer::TraceRandomRay(const Ray& ray, const Hit& hit, size_t k, FrameBuffers& buffers,
                              TraceContext& ctx, RenderStats& stats, Vec3& start) const {
    buffers.ids[buffers.At(k)] = -1;
    buffers.t[buffers.At(k)] = kInf;
    if (!hit.Valid()) return false;
    const Vec3 p = ray.origin + hit.t * ray.dir;
    Vec3 n = GeometricNormal(scene_, uint32_t(hit.primId), p);
    if (glm::dot(n, ray.dir) > 0.0f) n = -n;
    start = LeavingPoint(scene_, p, n, hit.primId);
    // Uniform on the sphere, folded into the normal's hemisphere.
    const double z = 2.0 * HashUniform(k, 1) - 1.0, phi = 2.0 * M_PI * HashUniform(k, 2);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    Vec3 dir = glm::normalize(Vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)));
    if (glm::dot(dir, n) < 0.0f) dir = -dir;
    const Ray random{start, dir, Interval{0.0f, kInf}};
    const Hit h = accel_.Intersect(random, ctx);
    stats.secondary += ctx.counters;
    ctx.counters = TraceCounters{};
    if (h.Valid()) {
        ++stats.secondaryHit;
        buffers.ids[buffers.At(k)] = h.primId;
        buffers.t[buffers.At(k)] = h.t;
    }
    return true;
}

Vec3 Renderer::SeenShare(size_t seen) const {
    const float share = scene_.lights.empty() ? 0.0f : float(seen) / float(scene_.lights.size());
    return Vec3(share);
}

void Renderer::TraceSecondary(const Ray& ray, const Hit& hit, size_t k, FrameBuffers& buffers,
                              TraceContext& ctx, RenderStats& stats) const {
    Vec3 start;
    if (!TraceRandomRay(ray, hit, k, buffers, ctx, stats, start)) return;
    size_t seen = 0;
    for (size_t li = 0; li < scene_.lights.size(); ++li) seen += LightSeen(start, li, ctx, stats);
    buffers.color[buffers.At(k)] = SeenShare(seen);
}

Hit Renderer::TraceEye(const Ray& ray, size_t k, bool record, FrameBuffers& buffers,
                       TraceContext& ctx, RenderStats& stats) const {
    const Hit hit = accel_.Intersect(ray, ctx);
    RecordEye(ray, hit, k, record, buffers, stats);
    // The eye ray's own counters; shading moves shadow-ray work to stats.shadow.
    stats.eye += ctx.counters;
    ctx.counters = TraceCounters{};
    return hit;
}

void Renderer::RecordEye(const Ray& ray, const Hit& hit, size_t k, bool record,
                         FrameBuffers& buffers, RenderStats& stats) const {
    if (hit.Valid()) ++stats.primaryHit;
    if (record) {
        buffers.ids[buffers.At(k)] = hit.primId;
        buffers.t[buffers.At(k)] = hit.Valid() ? hit.t : kInf;
        if (hit.Valid()) {
            const Vec3 p = ray.origin + hit.t * ray.dir;
            buffers.cosine[buffers.At(k)] =
                std::abs(glm::dot(ray.dir, GeometricNormal(scene_, uint32_t(hit.primId), p)));
        }
    }
}


namespace {

// The radical inverse of n in base b: the Halton sequence, whose first points already spread
// over the pixel (what adaptive sampling looks at first).
double RadicalInverse(uint64_t n, uint64_t b) {
    double inv = 1.0 / double(b), f = inv, r = 0.0;
    for (; n > 0; n /= b, f *= inv) r += f * double(n % b);
    return r;
}

double Fraction(double x) { return x - std::floor(x); }

}  // namespace

Vec3 Renderer::SamplePixel(int i, int j, size_t k, FrameBuffers& buffers, TraceContext& ctx,
                           RenderStats& stats) const {
    // Halton (2, 3) points shifted per pixel (Cranley-Patterson rotation), keyed on the pixel,
    // the sample and --seed: the same samples for every accelerator and rank layout.
    const uint64_t key = uint64_t(k) * 0x100000001B3ull ^ options_.seed * 0x9E3779B97F4A7C15ull;
    const double shiftX = HashUniform(key, 11), shiftY = HashUniform(key, 12);
    const int n = std::max(1, options_.spp);
    // Adaptive (Whitted's four-corner idea): look at 4 samples first and take the others only
    // where they differ by more than --adaptive in some channel.
    const int first = options_.adaptive > 0.0f ? std::min(4, n) : n;
    Vec3 sum(0.0f), lo(kInf), hi(-kInf);
    int taken = 0;
    for (int s = 0; s < n; ++s) {
        if (s == first) {
            const Vec3 spread = hi - lo;
            if (std::max(std::max(spread.x, spread.y), spread.z) <= options_.adaptive) {
                stats.adaptiveSaved += uint64_t(n - first);
                break;
            }
        }
        const double x = Fraction(RadicalInverse(uint64_t(s), 2) + shiftX);
        const double y = Fraction(RadicalInverse(uint64_t(s), 3) + shiftY);
        const Ray ray = camera_.ThroughImagePoint(i + x, j + y, frame_.width, frame_.height,
                                                  frame_.height);
        const Hit hit = TraceEye(ray, k, s == 0, buffers, ctx, stats);
        const Vec3 c = Shade(ray, hit, 1, 1.0f, ctx, stats);
        sum += c;
        lo = glm::min(lo, c);
        hi = glm::max(hi, c);
        ++taken;
    }
    return sum / float(taken);
}

void Renderer::TracePoint(int i, int row, FrameBuffers& buffers, TraceContext& ctx,
                          RenderStats& stats) const {
    const bool sampled = SamplesPixels();
    const size_t k = size_t(row) * size_t(frame_.GridWidth()) + size_t(i);
    // The point's cost, only when --aov cost asks for it: Total() sums every counter.
    const TraceCounters before = options_.aovCost ? stats.Total() : TraceCounters{};
    if (sampled) {
        buffers.color[buffers.At(k)] = SamplePixel(i, row, k, buffers, ctx, stats);
    } else {
        const Ray ray = GridRay(i, row);
        const Hit hit = TraceEye(ray, k, true, buffers, ctx, stats);
        if (options_.mode == Mode::kShade) buffers.color[buffers.At(k)] = Shade(ray, hit, 1, 1.0f, ctx, stats);
        if (options_.mode == Mode::kSecondary) TraceSecondary(ray, hit, k, buffers, ctx, stats);
    }
    if (!options_.aovCost) return;
    const TraceCounters after = stats.Total();
    buffers.cost[buffers.At(k)] = Vec3(float(after.attempted - before.attempted),
                           float(after.steps - before.steps),
                           float((after.attempted + after.avoided + after.rejectedByFace +
                                  after.skippedByMarks) -
                                 (before.attempted + before.avoided + before.rejectedByFace +
                                  before.skippedByMarks)));
}

void Renderer::TraceRow(int row, FrameBuffers& buffers, TraceContext& ctx,
                        RenderStats& stats, bool poll) const {
    for (int i = 0; i < frame_.GridWidth(); ++i) {
        TracePoint(i, row, buffers, ctx, stats);
        if (poll && i % kPollPoints == kPollPoints - 1) poll_();
    }
}

bool Renderer::SamplesPixels() const {
    return options_.mode == Mode::kShade && !frame_.corners &&
           (options_.spp > 1 || options_.adaptive > 0.0f);
}

bool Renderer::TilesEyeRays() const {
    // One eye ray a grid point, and no per-point cost (a packet's work is shared).
    return accel_.TracesPackets() && !SamplesPixels() && !options_.aovCost;
}

void Renderer::TraceBand(int row0, int nRows, FrameBuffers& buffers, TraceContext& ctx,
                         RenderStats& stats, bool poll) const {
    const int gw = frame_.GridWidth();
    for (int i0 = 0; i0 < gw; i0 += kTileSide) {
        if (poll && (i0 / kTileSide) % kPollTiles == kPollTiles - 1) poll_();
        Ray rays[kTileSide * kTileSide];
        size_t ks[kTileSide * kTileSide];
        size_t n = 0;
        for (int row = row0; row < row0 + nRows; ++row) {
            for (int i = i0; i < std::min(gw, i0 + kTileSide); ++i) {
                rays[n] = GridRay(i, row);
                ks[n++] = size_t(row) * size_t(gw) + size_t(i);
            }
        }
        Hit hits[kTileSide * kTileSide];
        accel_.IntersectMany(rays, n, ctx, hits);
        stats.eye += ctx.counters;
        ctx.counters = TraceCounters{};
        for (size_t q = 0; q < n; ++q) RecordEye(rays[q], hits[q], ks[q], true, buffers, stats);
        if (options_.mode == Mode::kShade) ShadeTile(rays, hits, ks, n, buffers, ctx, stats);
        if (options_.mode == Mode::kSecondary) {
            TraceTileSecondary(rays, hits, ks, n, buffers, ctx, stats);
        }
    }
}

void Renderer::ShadeTile(const Ray* rays, const Hit* hits, const size_t* ks, size_t n,
                         FrameBuffers& buffers, TraceContext& ctx, RenderStats& stats) const {
    const bool shadowsFirst = !scene_.lights.empty() && scene_.lights.size() <= kLightBatch;
    LitPoint lit[kTileSide * kTileSide];
    if (shadowsFirst) TraceTileShadows(rays, hits, n, lit, ctx, stats);
    for (size_t q = 0; q < n; ++q) {
        const LitPoint* known = shadowsFirst && hits[q].Valid() ? &lit[q] : nullptr;
        buffers.color[buffers.At(ks[q])] = Shade(rays[q], hits[q], 1, 1.0f, ctx, stats, known);
    }
}

template <typename RayOf, typename Answer>
void Renderer::TraceShadowsByLight(size_t n, RayOf&& rayOf, Answer&& answer, TraceContext& ctx,
                                   RenderStats& stats) const {
    constexpr size_t kTile = kTileSide * kTileSide;
    for (size_t li = 0; li < scene_.lights.size(); ++li) {
        Ray toward[kTile];
        size_t from[kTile];  // the rays' points in the tile
        size_t count = 0;
        for (size_t q = 0; q < n; ++q) {
            if (rayOf(q, li, toward[count])) from[count++] = q;
        }
        if (count == 0) continue;
        bool occluded[kTile];
        accel_.OccludedCoherent(toward, count, ctx, occluded);
        for (size_t r = 0; r < count; ++r) {
            stats.shadowBlocked += occluded[r] ? 1 : 0;
            answer(from[r], li, occluded[r]);
        }
    }
    stats.shadow += ctx.counters;
    ctx.counters = TraceCounters{};
}

void Renderer::TraceTileShadows(const Ray* rays, const Hit* hits, size_t n, LitPoint* lit,
                                TraceContext& ctx, RenderStats& stats) const {
    const size_t nLights = scene_.lights.size();
    for (size_t q = 0; q < n; ++q) {
        if (!hits[q].Valid()) continue;
        LitPoint& point = lit[q];
        point.surface = Surface(rays[q], hits[q]);
        LightRaysOf(point.surface.p, point.surface.ng, point.surface.nLight, hits[q].primId, 0,
                    nLights, point.rays, &stats);
    }
    TraceShadowsByLight(
        n,
        [&](size_t q, size_t li, Ray& ray) {
            if (!hits[q].Valid() || lit[q].rays.rayOf[li] < 0) return false;
            ray = lit[q].rays.shadows[lit[q].rays.rayOf[li]];
            return true;
        },
        [&](size_t q, size_t li, bool occluded) {
            lit[q].blocked[lit[q].rays.rayOf[li]] = occluded;
        },
        ctx, stats);
}

void Renderer::TraceTileSecondary(const Ray* rays, const Hit* hits, const size_t* ks, size_t n,
                                  FrameBuffers& buffers, TraceContext& ctx,
                                  RenderStats& stats) const {
    constexpr size_t kTile = kTileSide * kTileSide;
    Vec3 start[kTile];
    bool leaves[kTile];
    size_t seen[kTile] = {};
    for (size_t q = 0; q < n; ++q) {
        leaves[q] = TraceRandomRay(rays[q], hits[q], ks[q], buffers, ctx, stats, start[q]);
    }
    TraceShadowsByLight(
        n, [&](size_t q, size_t li, Ray& ray) { return leaves[q] && ShadowRay(start[q], li, ray); },
        [&](size_t q, size_t, bool occluded) { seen[q] += occluded ? 0 : 1; }, ctx, stats);
    for (size_t q = 0; q < n; ++q) {
        if (leaves[q]) buffers.color[buffers.At(ks[q])] = SeenShare(seen[q]);
    }
}

bool Renderer::RenderRows(const std::vector<int>& rows, FrameBuffers& buffers,
                          RenderStats& stats, ProgressBar* progress) const {
    // Work by bands: kTileSide consecutive rows traced by tiles when the accelerator walks
    // packets, else one row.
    std::vector<std::pair<size_t, int>> bands;  // first index into rows, rows in the band
    const int side = TilesEyeRays() ? kTileSide : 1;
    for (size_t r = 0; r < rows.size();) {
        int m = 1;
        while (m < side && r + size_t(m) < rows.size() && rows[r + size_t(m)] == rows[r] + m) ++m;
        bands.emplace_back(r, m);
        r += size_t(m);
    }
    std::atomic<size_t> next{0};
    const int nThreads = std::max(1, options_.threads);
    std::vector<RenderStats> perThread(static_cast<size_t>(nThreads));
    auto worker = [&](int tid) {
        const bool poll = tid == 0 && poll_;  // worker 0 runs on the calling thread
        TraceContext ctx(scene_.NumPrims());
        RenderStats& st = perThread[size_t(tid)];
        for (;;) {
            if (Interrupted()) return;
            const size_t b = next.fetch_add(1);
            if (b >= bands.size()) return;
            const auto [r, m] = bands[b];
            const uint64_t raysBefore = st.eye.rays + st.shadow.rays + st.secondary.rays;
            if (side > 1) {
                TraceBand(rows[r], m, buffers, ctx, st, poll);
            } else {
                TraceRow(rows[r], buffers, ctx, st, poll);
            }
            if (progress) {
                progress->Advance(size_t(m), st.eye.rays + st.shadow.rays + st.secondary.rays -
                                                 raysBefore);
            }
        }
    };
    std::mutex doneMutex;
    std::condition_variable doneCv;
    int running = nThreads - 1;
    std::vector<std::thread> pool;
    for (int t = 1; t < nThreads; ++t) {
        pool.emplace_back([&, t] {
            worker(t);
            std::lock_guard<std::mutex> lock(doneMutex);
            --running;
            doneCv.notify_one();
        });
    }
    worker(0);
    if (poll_) {
        // The other threads may have taken every band (or still trace theirs): the calling
        // thread keeps answering messages until they are done, so a PU never goes deaf.
        std::unique_lock<std::mutex> lock(doneMutex);
        do {
            lock.unlock();
            poll_();
            lock.lock();
        } while (!doneCv.wait_for(lock, std::chrono::milliseconds(1), [&] { return running == 0; }));
    }
    for (auto& th : pool) th.join();
    for (const RenderStats& s : perThread) stats += s;
    return !Interrupted();
}

std::vector<Vec3> ResolvePixels(const FrameSpec& frame, const std::vector<Vec3>& grid) {
    if (!frame.corners) return grid;
    std::vector<Vec3> out(size_t(frame.width) * size_t(frame.height));
    static_assert(sizeof(Vec3) == 3 * sizeof(float));
    ResolvePixelsInto(frame, grid, &out[0].x, 3);
    return out;
}

void ResolvePixelsInto(const FrameSpec& frame, const std::vector<Vec3>& grid, float* out,
                       size_t stride) {
    const size_t w = size_t(frame.width), gw = frame.corners ? size_t(frame.GridWidth()) : w;
    for (size_t j = 0; j < size_t(frame.height); ++j) {
        const Vec3* row = grid.data() + j * gw;
        float* to = out + j * w * stride;
        for (size_t i = 0; i < w; ++i, to += stride) {
            const Vec3 v = frame.corners ? 0.25f * (row[i] + row[i + 1] + row[i + gw] + row[i + gw + 1])
                                         : row[i];
            to[0] = v.x, to[1] = v.y, to[2] = v.z;
        }
    }
}

}  // namespace setmpi
