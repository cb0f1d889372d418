// Tracing an image: the ray grid (pixel centres, or the SPD corner grid), per-row work
// shared by threads, and what each ray gives (hit id and t, cosine, colour).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "common/accel/accel.h"
#include "common/render/camera.h"
#include "common/render/render_settings.h"
#include "common/util/progress.h"
#include "common/geometry/scene.h"

namespace setmpi {

// The grid of rays behind an image.
struct FrameSpec {
    int width = 0, height = 0;  // image pixels
    bool corners = false;       // SPD: (width+1) x (height+1) corner rays
    FovConvention fov = FovConvention::kEdges;
    int GridWidth() const { return corners ? width + 1 : width; }
    int GridHeight() const { return corners ? height + 1 : height; }
};

// Ray counts by kind, as the SPD procedure and interface.md count them.
struct RenderStats {
    TraceCounters eye, shadow, secondary;
    uint64_t primaryHit = 0, shadowBlocked = 0, secondaryHit = 0;
    uint64_t reflected = 0, refracted = 0;  // the secondary rays by kind (SPD's table)
    // Rays not traced: shadow rays to lights behind the surface, branches below --cutoff,
    // eye rays adaptive sampling left out.
    uint64_t shadowsBehind = 0, cutoffSaved = 0, adaptiveSaved = 0;
    RenderStats& operator+=(const RenderStats& o);
    TraceCounters Total() const;
};

// One value per grid ray, row-major from the top-left.
struct FrameBuffers {
    int gridWidth = 0, gridHeight = 0;
    std::vector<int32_t> ids;
    std::vector<float> t;
    std::vector<float> cosine;  // |dir . normal| of the primary hit, 0 for a miss
    std::vector<Vec3> color;    // shaded colour (mode shade)
    // The work of each grid point's whole tree of rays: x intersection tests (iAtt), y
    // steps of the structure (slices, boxes or octree leaves), z candidates the structure
    // handed over (tests, mailbox repeats, face rejections, marks), for --aov cost.
    std::vector<Vec3> cost;
    // Distributed runs with --aov cost: the AU that sent each grid point's first object list
    // (-1: none; empty in a single process).
    std::vector<int32_t> firstAu;
    // The grid point the buffers' first element holds: 0 for a whole grid, a band's first
    // point on a PU of the cached scheme (which holds one band, not the image).
    size_t firstPoint = 0;
    size_t At(size_t k) const { return k - firstPoint; }
    // `withCost`: --aov cost's buffer too (else `cost` stays empty: at 6144^2 its 450 MB cost
    // the one-process run of tetra 0.6 s to touch).
    void Resize(int w, int h, bool withCost);
    // Rows [row0, row0 + rows) of a grid w wide.
    void ResizeBand(int w, int row0, int rows, bool withCost);
    bool HasCost() const { return !cost.empty(); }
};

class Renderer {
public:
    // Where the accelerator walks packets, eye rays go to it by tiles of this side.
    static constexpr int kTileSide = 4;
    // Shading casts the shadow rays of this many lights at a time.
    static constexpr size_t kLightBatch = 8;
    Renderer(const Scene& scene, const Accelerator& accel, const RenderSettings& options,
             const FrameSpec& frame);
    // Traces the given grid rows into `buffers` with options.threads threads. Stops early
    // (leaving rows untouched) when interrupted; returns false then.
    bool RenderRows(const std::vector<int>& rows, FrameBuffers& buffers, RenderStats& stats,
                    ProgressBar* progress) const;
    // Called every few tiles (or points) by the thread that called RenderRows, never by the
    // others it starts: a distributed PU answers its messages while it traces a band, so
    // the hypercube's forwarding through it need not wait for the band's end.
    void SetPoll(std::function<void()> poll) { poll_ = std::move(poll); }

    // Traces grid point (i, row): its eye ray (or samples) and the tree of rays below it,
    // into `buffers` and `stats`. A processor unit calls this once per start ray.
    void TracePoint(int i, int row, FrameBuffers& buffers, TraceContext& ctx,
                    RenderStats& stats) const;
    const FrameSpec& Frame() const { return frame_; }
    // The eye ray of grid point (i, j): a pixel centre, or an SPD grid corner.
    // frame.fov says whether the view angle spans the image's edges or its outer pixel centres.
    Ray GridRay(int i, int j) const;

private:
    // What shading needs of the surface at a hit: point, normals, material.
    struct SurfaceAt {
        Vec3 p, ng, ns, nFacing, nLight;
        bool front = false, transmitter = false;
        const Material* m = nullptr;
    };
    // A hit point's shadow rays, by light of a batch.
    struct LightRays {
        Vec3 toward[kLightBatch];
        float cosine[kLightBatch];
        int rayOf[kLightBatch];  // the light's shadow ray, or -1: none
        Ray shadows[kLightBatch];
        size_t nRays = 0;
    };
    // A hit point whose direct light was worked out ahead, with its shadow rays' answers
    // (blocked, by ray).
    struct LitPoint {
        SurfaceAt surface;
        LightRays rays;
        bool blocked[kLightBatch];
    };
    // poll: this thread may call poll_ (the caller of RenderRows).
    void TraceRow(int row, FrameBuffers& buffers, TraceContext& ctx, RenderStats& stats,
                  bool poll) const;
    // Whether RenderRows traces by tiles (TraceBand): the accelerator walks packets, and
    // each grid point has one eye ray and no cost of its own (--aov cost).
    bool TilesEyeRays() const;
    // Mode shade with --spp or --adaptive: several eye rays a pixel (SamplePixel).
    bool SamplesPixels() const;
    // Eye rays by kTileSide x kTileSide tiles (the accelerator's packets): nRows grid rows
    // from row0, each point then shaded (or its secondary rays traced) as TracePoint does.
    void TraceBand(int row0, int nRows, FrameBuffers& buffers, TraceContext& ctx,
                   RenderStats& stats, bool poll) const;
    // Mode shade for a tile's n points (grid points ks): where the scene has at most
    // kLightBatch lights, the eye hits' shadow rays first (TraceTileShadows), then each
    // point shaded with them.
    void ShadeTile(const Ray* rays, const Hit* hits, const size_t* ks, size_t n,
                   FrameBuffers& buffers, TraceContext& ctx, RenderStats& stats) const;
    // The eye hits' surfaces and shadow rays, as Shade would cast them, traced light by light
    // across the tile and counted, into lit[q] for the points that hit.
    void TraceTileShadows(const Ray* rays, const Hit* hits, size_t n, LitPoint* lit,
                          TraceContext& ctx, RenderStats& stats) const;
    // Mode kSecondary for a tile's n points (grid points ks), their shadow rays traced light
    // by light across the tile.
    void TraceTileSecondary(const Ray* rays, const Hit* hits, const size_t* ks, size_t n,
                            FrameBuffers& buffers, TraceContext& ctx, RenderStats& stats) const;
    // The tile's shadow rays light by light (coherent rays, for the accelerator's packets),
    // counted: rayOf(q, light, ray) gives point q's ray (false: none), answer(q, light,
    // blocked) takes its answer.
    template <typename RayOf, typename Answer>
    void TraceShadowsByLight(size_t n, RayOf&& rayOf, Answer&& answer, TraceContext& ctx,
                             RenderStats& stats) const;
    // Whitted (1980) with the SPD conventions: the colour of `ray`, whose nearest hit is
    // `hit`, at depth `depth` of the intensity tree (the eye ray is 1): ambient, Lambert and
    // Phong per light with shadow rays, then reflection and refraction rays below maxDepth.
    // `weight` is the branch's share of the pixel (1 for the eye ray), for --cutoff.
    // lit: the hit's surface and shadow rays already worked out (TraceTileShadows).
    Vec3 Shade(const Ray& ray, const Hit& hit, int depth, float weight, TraceContext& ctx,
               RenderStats& stats, const LitPoint* lit = nullptr) const;
    SurfaceAt Surface(const Ray& ray, const Hit& hit) const;
    // The shadow rays of hit point p toward lights [first, last) (at most kLightBatch), of
    // those in front of the surface, counting in *stats those behind it. False: none.
    bool LightRaysOf(const Vec3& p, const Vec3& ng, const Vec3& nLight, int32_t primId,
                     size_t first, size_t last, LightRays& out, RenderStats* stats) const;
    // Adds to `c` the Lambert and Phong terms of the lights seen from the surface point
    // (shadow rays cast, in light order, unless `lit` has them), as Shade's first part.
    [[gnu::noinline]] void AddDirectLight(const SurfaceAt& s, const Vec3& toViewer,
                                          int32_t primId, Vec3& c, TraceContext& ctx,
                                          RenderStats& stats, const LitPoint* lit) const;
    // Traces a reflected or refracted ray and shades it at `depth`.
    Vec3 TraceSecondaryRay(const Ray& ray, int depth, float weight, TraceContext& ctx,
                           RenderStats& stats, bool refracted) const;
    // Mode shade with --spp or --adaptive: the pixel's colour from several eye rays.
    Vec3 SamplePixel(int i, int j, size_t k, FrameBuffers& buffers, TraceContext& ctx,
                     RenderStats& stats) const;
    // Casts the shadow ray from `start` to light `li`, counted in stats.shadow: whether the
    // light is seen (false also when start is on the light, where no ray is cast).
    bool LightSeen(const Vec3& start, size_t li, TraceContext& ctx, RenderStats& stats) const;
    // The shadow ray from `start` to light li; false when start is at the light.
    bool ShadowRay(const Vec3& start, size_t li, Ray& shadow) const;
    // Traces one eye ray; records the hit in the buffers when `record`.
    Hit TraceEye(const Ray& ray, size_t k, bool record, FrameBuffers& buffers, TraceContext& ctx,
                 RenderStats& stats) const;
    // Counts an eye ray's hit and, when `record`, writes it (id, t, cosine) to the buffers.
    void RecordEye(const Ray& ray, const Hit& hit, size_t k, bool record, FrameBuffers& buffers,
                   RenderStats& stats) const;
    // Mode kSecondary: the random ray (its hit goes to ids and t) and the shadow rays from
    // the eye ray's hit; the colour is the share of lights seen.
    void TraceSecondary(const Ray& ray, const Hit& hit, size_t k, FrameBuffers& buffers,
                        TraceContext& ctx, RenderStats& stats) const;
    // Its random ray, from `start` (the eye hit's leaving point); false for an eye ray
    // that missed (no secondary rays).
    bool TraceRandomRay(const Ray& ray, const Hit& hit, size_t k, FrameBuffers& buffers,
                        TraceContext& ctx, RenderStats& stats, Vec3& start) const;
    // Its colour: the share of lights seen.
    Vec3 SeenShare(size_t seen) const;


    const Scene& scene_;
    const Accelerator& accel_;
    const RenderSettings options_;
    FrameSpec frame_;
    Camera camera_;
    std::vector<Vec3> lightIntensity_;
    std::function<void()> poll_;  // SetPoll
};

// The image of `frame` from its grid: corners averaged 2x2 for SPD, else the grid itself.
std::vector<Vec3> ResolvePixels(const FrameSpec& frame, const std::vector<Vec3>& gridValues);
// The same into `out`: pixel p's three values at out[p * stride] onwards (an image's first
// channels, written in place of a copy: at 6144^2 each copy is 450 MB to touch).
void ResolvePixelsInto(const FrameSpec& frame, const std::vector<Vec3>& gridValues, float* out,
                       size_t stride);

}  // namespace setmpi
