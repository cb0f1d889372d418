#include "app/options.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <cmath>
#include <functional>
#include <sstream>
#include <thread>

#include "common/util/cpu_affinity.h"
#include "common/util/errors.h"
#include "set_git_commit.h"
#include "common/set/marks.h"

namespace setmpi {
namespace {

// One command-line option: how it is written, its argument, default and meaning.
struct OptionSpec {
    std::string names;  // "-o, --output" style: the first long or short name is matched
    std::string arg;    // empty: a flag
    std::string defaultValue;
    std::string help;
    std::function<void(Options&, const std::string& name, const std::string& value)> apply;
};

[[noreturn]] void Bad(const std::string& option, const std::string& value,
                      const std::string& expected) {
    throw UsageError("option " + option + ": '" + value + "' is not " + expected);
}

double ParseDouble(const std::string& option, const std::string& s) {
    double v = 0.0;
    const char* end = s.data() + s.size();
    auto [p, ec] = std::from_chars(s.data(), end, v);
    if (ec != std::errc() || p != end || !std::isfinite(v)) Bad(option, s, "a finite number");
    return v;
}

// A finite number in [lo, hi].
double ParseDoubleIn(const std::string& option, const std::string& s, double lo, double hi) {
    const double v = ParseDouble(option, s);
    if (v < lo || v > hi) {
        Bad(option, s, "a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v;
}

int64_t ParseInt(const std::string& option, const std::string& s, int64_t lo, int64_t hi) {
    int64_t v = 0;
    const char* end = s.data() + s.size();
    auto [p, ec] = std::from_chars(s.data(), end, v);
    if (ec != std::errc() || p != end || v < lo || v > hi) {
        Bad(option, s, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v;
}

std::vector<double> ParseList(const std::string& option, const std::string& s, size_t nMin,
                              size_t nMax) {
    std::vector<double> out;
    std::stringstream ss(s);
    std::string part;
    while (std::getline(ss, part, ',')) out.push_back(ParseDouble(option, part));
    if (out.size() < nMin || out.size() > nMax || s.empty() || s.back() == ',') {
        Bad(option, s,
            nMin == nMax ? std::to_string(nMin) + " comma-separated numbers"
                         : std::to_string(nMin) + " to " + std::to_string(nMax) +
                               " comma-separated numbers");
    }
    return out;
}

DVec3 ParseVec3(const std::string& option, const std::string& s) {
    auto v = ParseList(option, s, 3, 3);
    return DVec3(v[0], v[1], v[2]);
}

void ParseWxH(const std::string& option, const std::string& s, int& w, int& h) {
    const size_t x = s.find('x');
    if (x == std::string::npos) Bad(option, s, "WxH (for example 512x512)");
    w = int(ParseInt(option, s.substr(0, x), 1, 1 << 16));
    h = int(ParseInt(option, s.substr(x + 1), 1, 1 << 16));
}

const std::vector<OptionSpec>& Specs() {
    static const std::vector<OptionSpec> specs = {
        {"-o, --output", "FILE.exr", "SCENE-STEM.exr in the current folder",
         "output image (OpenEXR, linear RGB; depth in --mode primary)",
         [](Options& o, auto&, auto& v) { o.outputExr = v; }},
        {"--preview", "FILE.png|none", "beside the EXR",
         "PNG preview (see --preview-encoding); none: no PNG at all (nor --aov cost's heat maps), "
         "which saves encoding a large image",
         [](Options& o, auto&, auto& v) {
             o.previewPng = v == "none" ? std::string() : v;
             o.noPreview = v == "none";
         }},
        {"--preview-encoding", "display|srgb", "display for NFF scenes, srgb for OBJ",
         "the preview's bytes: the colours as display values, as the SPD reference images "
         "show them, or the linear image sRGB-encoded (the EXR stays linear)",
         [](Options& o, auto& n, auto& v) {
             if (v == "display") o.previewEncoding = PreviewEncoding::kDisplay;
             else if (v == "srgb") o.previewEncoding = PreviewEncoding::kSrgb;
             else Bad(n, v, "display or srgb");
         }},
        {"--res", "WxH", "the scene's resolution (512x512 with --spd)",
         "image size in pixels",
         [](Options& o, auto& n, auto& v) {
             int w, h;
             ParseWxH(n, v, w, h);
             o.scene.width = w;
             o.scene.height = h;
         }},
        {"--spp", "N", "1", "samples per pixel",
         [](Options& o, auto& n, auto& v) { o.render.spp = int(ParseInt(n, v, 1, 4096)); }},
        {"--spd", "", "off",
         "the SPD testing procedure: 512x512 from a 513x513 grid of corner rays, depth 5",
         [](Options& o, auto&, auto&) { o.scene.spd = true; }},
        {"--fov", "edges|centers", "edges",
         "the view angle spans the image from its top edge to its bottom edge, or (centers, "
         "NFF.TXT's wording) the centres of its top and bottom pixel rows; with --spd the "
         "corner grid then reaches half a pixel beyond",
         [](Options& o, auto& n, auto& v) {
             if (v == "edges") o.fov = FovConvention::kEdges;
             else if (v == "centers") o.fov = FovConvention::kCenters;
             else Bad(n, v, "edges or centers");
         }},
        {"--mode", "shade|primary|secondary", "shade",
         "full shading; the nearest hit of one ray per pixel; or per pixel a random ray and "
         "shadow rays from the eye ray's hit (the last two are traversal benchmarks)",
         [](Options& o, auto& n, auto& v) {
             if (v == "shade") o.render.mode = Mode::kShade;
             else if (v == "primary") o.render.mode = Mode::kPrimary;
             else if (v == "secondary") o.render.mode = Mode::kSecondary;
             else Bad(n, v, "shade, primary or secondary");
         }},
        {"--hits", "FILE.bin", "none",
         "with --mode primary or --spd: the hit map (interface.md format); with --mode "
         "secondary the hits of the random rays",
         [](Options& o, auto&, auto& v) { o.hitsPath = v; }},
        {"--stats", "FILE.json", "none", "statistics as JSON",
         [](Options& o, auto&, auto& v) { o.statsPath = v; }},
        {"--accel", "set|octree|classical|set-octree", "set",
         "acceleration structure: SET, Glassner octree, brute force, or SET inside each "
         "non-blank leaf of an octree (8.4)",
         [](Options& o, auto& n, auto& v) {
             if (v == "set") o.accel.kind = AccelKind::kSet;
             else if (v == "octree") o.accel.kind = AccelKind::kOctree;
             else if (v == "classical") o.accel.kind = AccelKind::kClassical;
             else if (v == "set-octree") o.accel.kind = AccelKind::kSetOctree;
             else Bad(n, v, "set, octree, classical or set-octree");
         }},
        {"--cells", "N|NxM", "8x8", "SET cells per slice with --cell-size count",
         [](Options& o, auto& n, auto& v) {
             if (v.find('x') != std::string::npos) {
                 ParseWxH(n, v, o.accel.set.cellsU, o.accel.set.cellsV);
             } else {
                 o.accel.set.cellsU = o.accel.set.cellsV = int(ParseInt(n, v, 1, 1 << 16));
             }
         }},
        {"--cell-size", "count|fixed|varying", "varying",
         "SET cell sizing: N x M per slice (--cells), one size for all, or per slice (5.6.1)",
         [](Options& o, auto& n, auto& v) {
             if (v == "count") o.accel.set.sizing = CellSizing::kCount;
             else if (v == "fixed") o.accel.set.sizing = CellSizing::kFixed;
             else if (v == "varying") o.accel.set.sizing = CellSizing::kVarying;
             else Bad(n, v, "count, fixed or varying");
         }},
        {"--cell-store", "array|list|quadtree", "array",
         "SET slice walk: how a slice keeps its cells' object lists (8.5): an offset per cell; "
         "one list per slice (an alias: exactly --cell-size count --cells 1); or a quadtree "
         "over the cells that stops where they are all empty or one cell is left",
         [](Options& o, auto& n, auto& v) {
             o.accel.set.cellStore = CellStore::kArray;
             if (v == "list") {
                 o.accel.set.sizing = CellSizing::kCount;
                 o.accel.set.cellsU = o.accel.set.cellsV = 1;
             } else if (v == "quadtree") {
                 o.accel.set.cellStore = CellStore::kQuadtree;
             } else if (v != "array") {
                 Bad(n, v, "array, list or quadtree");
             }
             o.cellStoreList = v == "list";
         }},
        {"--repeat-check", "mailbox|unmark", "mailbox",
         "SET slice walk: how a ray skips an object it has tested: a stamp per object (5.4.2), "
         "or by deleting it from the ray's scratch copy of the slices' object lists, copied "
         "back after the ray (8.8's unmarking; `avoided` then counts the deleted entries met)",
         [](Options& o, auto& n, auto& v) {
             if (v == "mailbox") o.accel.set.repeatCheck = RepeatCheck::kMailbox;
             else if (v == "unmark") o.accel.set.repeatCheck = RepeatCheck::kUnmark;
             else Bad(n, v, "mailbox or unmark");
         }},
        {"--walk", "bricks|slices", "bricks",
         "SET traversal: the slices' faces gathered into boxes (fast), or slice by slice (5.4.3)",
         [](Options& o, auto& n, auto& v) {
             if (v == "bricks") o.accel.set.walk = SetWalk::kBricks;
             else if (v == "slices") o.accel.set.walk = SetWalk::kSlices;
             else Bad(n, v, "bricks or slices");
         }},
        {"--brick-grid", "auto|coarse|fine", "auto",
         "SET brick walk: the grid of boxes, chosen per scene by tracing a sample of rays "
         "through both, or forced",
         [](Options& o, auto& n, auto& v) {
             if (v == "auto") o.accel.set.brickGrid = BrickGrid::kAuto;
             else if (v == "coarse") o.accel.set.brickGrid = BrickGrid::kCoarse;
             else if (v == "fine") o.accel.set.brickGrid = BrickGrid::kFine;
             else Bad(n, v, "auto, coarse or fine");
         }},
        {"--set-budget", "auto|fast|SIZE", "auto",
         "SET brick walk: the memory its index may take; fast: the fastest bricks whatever "
         "they weigh; SIZE (e.g. 300M): the fastest that keep the whole structure within "
         "SIZE (else the smallest there are); auto: fast below 50,000 primitives, from there "
         "bricks of four times the faces (as fast there), or more where needed to keep "
         "within 300 bytes a primitive",
         [](Options& o, auto& n, auto& v) {
             if (v == "auto") o.accel.set.budget = SetBudget::kAuto;
             else if (v == "fast") o.accel.set.budget = SetBudget::kFast;
             else {
                 o.accel.set.budget = SetBudget::kBytes;
                 o.accel.set.budgetBytes = ParseByteSize(n, v);
             }
         }},
        {"--marking", "cubical|LIST|all", "cubical",
         "SET marks beyond cubical extents, LIST of: sphere (central slices, 6.2, corrected), "
         "plane (1T/2T/12T sides and the Lemma 19 filter, 6.3), new (7.16: planar primitives "
         "marked on the boxes they pass through)",
         [](Options& o, auto& n, auto& v) {
             if (!ParseMarking(v, o.accel.set.marking)) {
                 Bad(n, v, "cubical, all, or a comma list of sphere, plane and new");
             }
         }},
        {"--packets", "on|off", kPacketsByDefault ? "on" : "off (a build without AVX)",
         "SET brick walk: eye rays and their shadow rays walk the boxes in packets (4 x 4 "
         "pixels; 16, 8 or 4 rays as the build's vectors hold), each box read once for all "
         "(the hits are the same; steps count a packet's box once)",
         [](Options& o, auto& n, auto& v) {
             if (v == "on") o.accel.set.packets = true;
             else if (v == "off") o.accel.set.packets = false;
             else Bad(n, v, "on or off");
         }},
        {"--no-blank-bypass", "", "bypass on",
         "SET slice walk: no octree marking of blank volumes (dissertation 5.5.3)",
         [](Options& o, auto&, auto&) { o.accel.set.blankBypass = false; }},
        {"--no-column-skip", "", "skip on",
         "SET slice walk: every slice, without the column index that skips empty ones",
         [](Options& o, auto&, auto&) { o.accel.set.emptySkip = false; }},
        {"--trace-pixel", "X,Y", "none",
         "print the walk of pixel (X, Y)'s eye ray (boxes or slices, faces, marks, tests) and stop",
         [](Options& o, auto& n, auto& v) {
             auto c = ParseList(n, v, 2, 2);
             if (c[0] < 0 || c[1] < 0 || c[0] != std::floor(c[0]) || c[1] != std::floor(c[1])) {
                 Bad(n, v, "two non-negative pixel coordinates X,Y");
             }
             o.tracePixel = std::make_pair(int(c[0]), int(c[1]));
         }},
        {"--verify-every", "N", "off",
         "after the render, trace every N-th eye ray of the ray grid again by brute force and "
         "compare the hits bit for bit (statistics: verify); any difference is an error and "
         "no output is written",
         [](Options& o, auto& n, auto& v) { o.verifyEvery = uint64_t(ParseInt(n, v, 1, 1ll << 40)); }},
        {"--octree-height", "H", "10", "octree: maximum height (0: one leaf)",
         [](Options& o, auto& n, auto& v) {
             o.accel.octree.maxHeight = int(ParseInt(n, v, 0, 20));
         }},
        {"--octree-bucket", "N", "8", "octree: split a node holding more than N objects",
         [](Options& o, auto& n, auto& v) {
             o.accel.octree.bucketSize = int(ParseInt(n, v, 1, 1 << 20));
         }},
        {"--set-octree-bucket", "N", "512",
         "set-octree: split an octree node holding more than N objects (each non-blank leaf "
         "gets a SET of its own; the height and smallest voxel are --octree-height and "
         "--octree-min-voxel)",
         [](Options& o, auto& n, auto& v) { o.accel.setOctreeBucket = int(ParseInt(n, v, 1, 1 << 24)); }},
        {"--octree-min-voxel", "F", "1e-4",
         "octree: smallest voxel edge, as a fraction of the root's edge",
         [](Options& o, auto& n, auto& v) {
             const double f = ParseDouble(n, v);
             if (!(f > 0 && f <= 1)) Bad(n, v, "in (0, 1]");
             o.accel.octree.minVoxelFraction = float(f);
         }},
        {"--shadow-normal", "facing|outward", "facing",
         "the normal whose N.L > 0 lets a hit on a transmitter cast a shadow ray: facing the "
         "arriving ray, or outward also for hits from inside",
         [](Options& o, auto& n, auto& v) {
             if (v == "facing") o.render.shadowNormal = ShadowNormal::kFacing;
             else if (v == "outward") o.render.shadowNormal = ShadowNormal::kOutward;
             else Bad(n, v, "facing or outward");
         }},
        {"--scale", "S", "1",
         "scale the whole scene (geometry, camera, lights) by S > 0 at load, in double",
         [](Options& o, auto& n, auto& v) {
             o.scene.scale = ParseDouble(n, v);
             if (!(o.scene.scale > 0.0) || o.scene.scale > 1e20 || o.scene.scale < 1e-20) {
                 Bad(n, v, "a number in [1e-20, 1e20]");
             }
         }},
        {"--translate", "X,Y,Z", "0,0,0",
         "move the whole scene by (X, Y, Z) at load, after --scale (numerical stress tests)",
         [](Options& o, auto& n, auto& v) {
             auto c = ParseList(n, v, 3, 3);
             o.scene.translate = DVec3(c[0], c[1], c[2]);
         }},
        {"--reference", "FILE.exr", "none",
         "report the image's error against this EXR (RMSE, largest difference, PSNR) in the "
         "statistics and the summary; the same --res",
         [](Options& o, auto&, auto& v) { o.referenceExr = v; }},
        {"--aov", "cost", "none",
         "add EXR channels cost.tests, cost.steps and cost.candidates (per pixel: intersection "
         "tests, slices or boxes stepped, candidates met, over its whole ray tree) and PNG heat "
         "maps of them beside the preview",
         [](Options& o, auto& n, auto& v) {
             if (v == "cost") o.render.aovCost = true;
             else Bad(n, v, "cost");
         }},
        {"--cutoff", "W", "0 (off)",
         "stop a branch of the intensity tree whose weight in the pixel falls below W "
         "(adaptive tree depth; not with --spd)",
         [](Options& o, auto& n, auto& v) {
             o.render.cutoff = float(ParseDoubleIn(n, v, 0.0, 1.0));
         }},
        {"--adaptive", "TOL", "0 (off)",
         "with --spp N: trace 4 samples of a pixel, and the other N - 4 only where they differ "
         "by more than TOL in some channel (not with --spd)",
         [](Options& o, auto& n, auto& v) {
             o.render.adaptive = float(ParseDoubleIn(n, v, 0.0, 1e30));
         }},
        {"--max-depth", "D", "5", "maximum depth of the intensity tree (eye ray = 1)",
         [](Options& o, auto& n, auto& v) { o.render.maxDepth = int(ParseInt(n, v, 1, 64)); }},
        {"--two-sided", "none|patches|all", "none",
         "make pp patches, or everything, two-sided (transmitters always are)",
         [](Options& o, auto& n, auto& v) {
             if (v == "none") o.scene.twoSided = TwoSided::kNone;
             else if (v == "patches") o.scene.twoSided = TwoSided::kPatches;
             else if (v == "all") o.scene.twoSided = TwoSided::kAll;
             else Bad(n, v, "none, patches or all");
         }},
        {"--half", "", "off", "write the EXR in half floats instead of floats",
         [](Options& o, auto&, auto&) { o.halfFloat = true; }},
        {"--exr-compression", "piz|zip|none", "piz",
         "the EXR's lossless compression: piz is the smallest on renders, none writes about 1.6x "
         "larger files in a tenth of the time",
         [](Options& o, auto& n, auto& v) {
             if (v == "piz") o.exrCompression = ExrCompression::kPiz;
             else if (v == "zip") o.exrCompression = ExrCompression::kZip;
             else if (v == "none") o.exrCompression = ExrCompression::kNone;
             else Bad(n, v, "piz, zip or none");
         }},
        {"--from", "X,Y,Z", "the scene's", "camera position",
         [](Options& o, auto& n, auto& v) { o.scene.from = ParseVec3(n, v); }},
        {"--at", "X,Y,Z", "the scene's", "point at the image centre",
         [](Options& o, auto& n, auto& v) { o.scene.at = ParseVec3(n, v); }},
        {"--up", "X,Y,Z", "the scene's", "camera up vector",
         [](Options& o, auto& n, auto& v) {
             o.scene.up = ParseVec3(n, v);
             if (glm::length(*o.scene.up) == 0.0) Bad(n, v, "a non-zero vector");
         }},
        {"--angle", "DEG", "the scene's", "vertical view angle in degrees",
         [](Options& o, auto& n, auto& v) {
             o.scene.angle = ParseDouble(n, v);
             if (!(*o.scene.angle > 0 && *o.scene.angle < 180)) Bad(n, v, "an angle in (0, 180)");
         }},
        {"--light", "X,Y,Z[,R,G,B]", "the scene's",
         "a positional light; repeat for more; replaces the scene's lights",
         [](Options& o, auto& n, auto& v) {
             auto c = ParseList(n, v, 3, 6);
             if (c.size() != 3 && c.size() != 6) Bad(n, v, "3 or 6 comma-separated numbers");
             LightOverride l;
             l.position = DVec3(c[0], c[1], c[2]);
             if (c.size() == 6) {
                 l.color = Vec3(float(c[3]), float(c[4]), float(c[5]));
                 l.hasColor = true;
             }
             o.scene.lights.push_back(l);
         }},
        {"--seed", "N", "1", "seed of every random choice",
         [](Options& o, auto& n, auto& v) {
             o.render.seed = uint64_t(ParseInt(n, v, 0, INT64_MAX));
         }},
        {"--scheme", "cached|requests", "cached",
         "mpirun with SET: each PU keeps SET's bricks, built by the first AU and sent whole at "
         "the set-up, and traces bands of the image as one process does (cached); or PUs ask "
         "the AUs for the object lists of every ray window they walk, keeping nothing "
         "(requests: the dissertation's PARALLEL_SET, 8.3; --cache-cells, --controller, "
         "--batch, --in-flight, --window, --hot-slices, --storage and --k shape it)",
         [](Options& o, auto& n, auto& v) {
             if (v == "cached") o.dist.scheme = Scheme::kCached;
             else if (v == "requests") o.dist.scheme = Scheme::kRequests;
             else Bad(n, v, "cached or requests");
         }},
        {"--intersect-tree", "P[,L]", "1",
         "mpirun --scheme requests (8.6): a PU hands a window's candidate list longer than L "
         "[16] to the subcube of up to P = 2^j PU ranks around it, which test it in shares and "
         "reduce the nearest hit along the subcube's links (ties to the lower id, as "
         "everywhere); P 1: each PU tests its own lists",
         [](Options& o, auto& n, auto& v) {
             const size_t comma = v.find(',');
             const int64_t p = ParseInt(n, v.substr(0, comma), 1, 64);
             if (p & (p - 1)) Bad(n, v, "a power of 2 up to 64, then optionally ,L");
             o.dist.intersectTree = int(p);
             if (comma != std::string::npos) {
                 o.dist.intersectTreeMin = int(ParseInt(n, v.substr(comma + 1), 0, 1 << 30));
             }
         }},
        {"--roles", "split|merged", "split",
         "mpirun: host, PUs and AUs on their own ranks (split), or every rank both PU and AU "
         "with rank 0 also the host (merged, 8.3.7; np = 2 needs it)",
         [](Options& o, auto& n, auto& v) {
             if (v == "split") o.dist.roles = Roles::kSplit;
             else if (v == "merged") o.dist.roles = Roles::kMerged;
             else Bad(n, v, "split or merged");
         }},
        {"--au", "M", "one per 8 ranks (at least 1)",
         "mpirun, split roles: how many ranks are auxiliary units (the rest after the host are PUs)",
         [](Options& o, auto& n, auto& v) { o.dist.aus = int(ParseInt(n, v, 1, 1 << 20)); }},
        {"--storage", "consecutive|interleaved", "consecutive",
         "how the slices (x, then y, then z) are dealt to the AUs (8.3.5): t by t, or each "
         "next slice k units on (--k)",
         [](Options& o, auto& n, auto& v) {
             if (v == "consecutive") o.dist.storage = StorageScheme::kConsecutive;
             else if (v == "interleaved") o.dist.storage = StorageScheme::kInterleaved;
             else Bad(n, v, "consecutive or interleaved");
         }},
        {"--k", "K", "1",
         "interleaved storage: the slice after one on AU a goes to AU (a + K) mod m (a K "
         "sharing a factor with m leaves units empty, which the statistics report)",
         [](Options& o, auto& n, auto& v) { o.dist.k = int(ParseInt(n, v, 1, 1 << 20)); }},
        {"--schedule", "on-demand|round-robin", "on-demand",
         "how the host hands start rays to PUs (8.3.1): when a PU asks, or dealt in turn",
         [](Options& o, auto& n, auto& v) {
             if (v == "on-demand") o.dist.schedule = Schedule::kOnDemand;
             else if (v == "round-robin") o.dist.schedule = Schedule::kRoundRobin;
             else Bad(n, v, "on-demand or round-robin");
         }},
        {"--controller", "replicated|host|rank", "replicated",
         "the object controller (8.3.4), the slice -> AU map: a table on every PU, on the "
         "host (requests pass through it), or on a rank of its own (split roles)",
         [](Options& o, auto& n, auto& v) {
             if (v == "replicated") o.dist.controller = Controller::kReplicated;
             else if (v == "host") o.dist.controller = Controller::kHost;
             else if (v == "rank") o.dist.controller = Controller::kRank;
             else Bad(n, v, "replicated, host or rank");
         }},
        {"--topology", "hypercube|full", "hypercube",
         "messages between neighbours only, forwarded hop by hop by e-cube routing; or sent "
         "directly (the emulation off, for comparison)",
         [](Options& o, auto& n, auto& v) {
             if (v == "hypercube") o.dist.topology = Topology::kHypercube;
             else if (v == "full") o.dist.topology = Topology::kFull;
             else Bad(n, v, "hypercube or full");
         }},
        {"--batch", "N", "512",
         "most object-list requests a PU packs into one message to an AU (the AU answers each "
         "message with one)",
         [](Options& o, auto& n, auto& v) { o.dist.batch = int(ParseInt(n, v, 1, 1 << 20)); }},
        {"--in-flight", "N", "4096", "start rays (intensity trees) a PU traces at once",
         [](Options& o, auto& n, auto& v) { o.dist.inFlight = int(ParseInt(n, v, 1, 1 << 16)); }},
        {"--cache-cells", "N", "0",
         "PU cache of received object lists, N lists (0: the dissertation's pure request scheme)",
         [](Options& o, auto& n, auto& v) { o.dist.cacheCells = int(ParseInt(n, v, 0, 1 << 24)); }},
        {"--node-memory", "SIZE|ipsc1|ipsc2|ipsc860", "no limit",
         "mpirun with SET: what PARALLEL_SET may keep on one rank, as on the iPSC's nodes "
         "(ipsc1 512K as in 8.3.7, ipsc2 4M, ipsc860 8M, the base node of each): an AU's "
         "share of the structure and a PU's bricks or cached boxes. Cached scheme: PUs whose "
         "bricks do not fit keep the boxes they use instead, least recently used out first, and "
         "ask the AUs for the others; AUs whose shares do not fit stop the run (exit 2, naming "
         "how many AUs it needs)",
         [](Options& o, auto& n, auto& v) {
             o.dist.nodeMemoryName.clear();
             if (v == "ipsc1" || v == "ipsc2" || v == "ipsc860") {
                 o.dist.nodeMemoryName = v;
                 o.dist.nodeMemoryBytes = v == "ipsc1" ? 512ull << 10
                                          : v == "ipsc2" ? 4ull << 20
                                                         : 8ull << 20;
             } else {
                 o.dist.nodeMemoryBytes = ParseByteSize(n, v);
             }
         }},
        {"--hot-slices", "N", "0",
         "AUs count the candidates they report per slice; the statistics name the N slices that "
         "drew the most (0: no counting)",
         [](Options& o, auto& n, auto& v) { o.dist.hotSlices = int(ParseInt(n, v, 0, 1 << 20)); }},
        {"--window", "F", "0.5",
         "a PU asks for the object lists of a ray in windows of t, the first F of its path "
         "through the scene box, each next one twice as long",
         [](Options& o, auto& n, auto& v) { o.dist.firstWindow = float(ParseDoubleIn(n, v, 1e-6, 1.0)); }},
        {"--timeout", "S", "120",
         "watchdog: a rank waiting S seconds without a message ends the job, naming who is silent",
         [](Options& o, auto& n, auto& v) { o.dist.timeoutSeconds = ParseDoubleIn(n, v, 0.1, 1e6); }},
        {"--backoff", "MIN,MAX", "50,500",
         "a rank with nothing to do sleeps MIN microseconds, then twice as long each time up to "
         "MAX, until a message comes (longer: less CPU spent waiting, more latency)",
         [](Options& o, auto& n, auto& v) {
             const auto b = ParseList(n, v, 2, 2);
             if (b[0] < 1 || b[1] < b[0] || b[1] > 1e6 || b[0] != std::floor(b[0]) || b[1] != std::floor(b[1])) {
                 Bad(n, v, "two whole numbers of microseconds 1 <= MIN <= MAX <= 1000000");
             }
             o.dist.backoffMinUs = int(b[0]);
             o.dist.backoffMaxUs = int(b[1]);
         }},
        {"--sched-policy", "batch|normal", "batch",
         "the ranks' scheduling policy: batch (a waking rank does not preempt a working one, "
         "which keeps the tracing ranks' caches warm when ranks outnumber cores) or the "
         "system's normal one",
         [](Options& o, auto& n, auto& v) {
             if (v != "batch" && v != "normal") Bad(n, v, "batch or normal");
             o.dist.schedBatch = v == "batch";
         }},
        {"--fault", "kill:R:N|hang:R:N", "none",
         "fault injection for tests: rank R raises SIGKILL on itself (kill) or stops answering "
         "(hang) right after its N-th point-to-point send",
         [](Options& o, auto& n, auto& v) {
             const size_t c1 = v.find(':'), c2 = v.find(':', c1 == std::string::npos ? 0 : c1 + 1);
             if (c1 == std::string::npos || c2 == std::string::npos) Bad(n, v, "kill:R:N or hang:R:N");
             const std::string kind = v.substr(0, c1);
             if (kind == "kill") o.dist.fault = FaultKind::kKill;
             else if (kind == "hang") o.dist.fault = FaultKind::kHang;
             else Bad(n, v, "kill:R:N or hang:R:N");
             o.dist.faultRank = int(ParseInt(n, v.substr(c1 + 1, c2 - c1 - 1), 0, 1 << 20));
             o.dist.faultAfterSends = uint64_t(ParseInt(n, v.substr(c2 + 1), 1, int64_t(1) << 40));
         }},
        {"--model-costs", "T,S,H,V,M,B,P[,R[,E]]", "none",
         "--model here: this machine's seconds per test, step, traced ray, served request, "
         "message, byte and hop, and optionally per start ray a PU traces and the exponent E "
         "of the ranks' contention for the cores (scripts/check/model-check measures them)",
         [](Options& o, auto& n, auto& v) {
             o.dist.modelCosts = ParseList(n, v, 7, 9);
             for (double c : o.dist.modelCosts) {
                 if (c < 0) {
                     Bad(n, v, "seven to nine costs in seconds (and an exponent), none negative");
                 }
             }
             if (o.dist.modelCosts.size() == 9 && o.dist.modelCosts[8] > 2) {
                 Bad(n, v, "a contention exponent E of at most 2");
             }
         }},
        {"--model", "ipsc1|ipsc2|ipsc860|here", "none",
         "predict the run time on the original hypercube (or, with here and --model-costs, on "
         "this machine) from the measured counts (docs/ipsc-model.md)",
         [](Options& o, auto& n, auto& v) {
             if (v != "ipsc1" && v != "ipsc2" && v != "ipsc860" && v != "here") {
                 Bad(n, v, "ipsc1, ipsc2, ipsc860 or here");
             }
             o.dist.model = v;
         }},
        {"--threads", "N", "the cores available for a single process, 1 per rank under mpirun",
         "worker threads inside one process (a PU of a distributed run traces its trees on "
         "fibers of one thread); benchmarks of one thread say --threads 1",
         [](Options& o, auto& n, auto& v) {
             o.render.threads = int(ParseInt(n, v, 1, 1024));
             o.threadsGiven = true;
         }},
        {"--max-memory", "SIZE", "half of physical memory",
         "stop before building structures larger than this (e.g. 4G, 512M)",
         [](Options& o, auto& n, auto& v) { o.accel.maxMemoryBytes = ParseByteSize(n, v); }},
        {"-q, --quiet", "", "off", "no progress bar, no summary",
         [](Options& o, auto&, auto&) { o.quiet = true; }},
        {"--progress", "", "on when stderr is a terminal", "force the progress bar on",
         [](Options& o, auto&, auto&) { o.progress = true; }},
        {"--no-progress", "", "", "force the progress bar off",
         [](Options& o, auto&, auto&) { o.progress = false; }},
        {"-h, --help", "", "", "this text", nullptr},
        {"--version", "", "", "version and build information", nullptr},
    };
    return specs;
}

bool Matches(const OptionSpec& spec, const std::string& name) {
    std::stringstream ss(spec.names);
    std::string n;
    while (std::getline(ss, n, ',')) {
        while (!n.empty() && n.front() == ' ') n.erase(n.begin());
        if (n == name) return true;
    }
    return false;
}

}  // namespace

const char* AccelName(AccelKind a) {
    switch (a) {
        case AccelKind::kSet: return "set";
        case AccelKind::kOctree: return "octree";
        case AccelKind::kClassical: return "classical";
        case AccelKind::kSetOctree: return "set-octree";
    }
    return "?";
}

uint64_t ParseByteSize(const std::string& option, const std::string& value) {
    if (value.empty()) Bad(option, value, "a size such as 4G, 512M or 1000000");
    std::string digits = value;
    uint64_t mult = 1;
    const char last = char(std::toupper(static_cast<unsigned char>(value.back())));
    if (last == 'K' || last == 'M' || last == 'G' || last == 'T') {
        digits.pop_back();
        mult = last == 'K' ? 1ull << 10 : last == 'M' ? 1ull << 20 : last == 'G' ? 1ull << 30 : 1ull << 40;
    }
    const double v = ParseDouble(option, digits);
    if (!(v > 0) || v * double(mult) > 1e18) Bad(option, value, "a positive size such as 4G");
    return uint64_t(v * double(mult));
}

void ResolveThreads(Options& options, bool underMpirun) {
    if (options.threadsGiven) return;
    options.render.threads = underMpirun ? 1 : std::min(AvailableCores(), 1024);
}

PreviewEncoding PreviewEncodingOf(const Options& options) {
    if (options.previewEncoding) return *options.previewEncoding;
    // NFF colours are display values (the SPD images); OBJ/MTL colours are linear reflectances.
    std::string ext = std::filesystem::path(options.scene.scenePath).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".obj" ? PreviewEncoding::kSrgb : PreviewEncoding::kDisplay;
}

uint64_t DefaultMaxMemory() {
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long pageSize = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || pageSize <= 0) return 4ull << 30;
    return uint64_t(pages) * uint64_t(pageSize) / 2;
}

ParseOutcome ParseOptions(int argc, const char* const* argv, Options& options) {
    options.argv.assign(argv, argv + argc);
    const auto& specs = Specs();
    std::vector<std::string> given;  // the options on the command line, by their names
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "-h" || arg == "--help") return ParseOutcome::kHelp;
        if (arg == "--version") return ParseOutcome::kVersion;
        if (arg.size() > 1 && arg[0] == '-') {
            std::string name = arg, value;
            bool hasInlineValue = false;
            if (const size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
                name = arg.substr(0, eq);
                value = arg.substr(eq + 1);
                hasInlineValue = true;
            }
            const OptionSpec* spec = nullptr;
            for (const auto& s : specs) {
                if (Matches(s, name)) spec = &s;
            }
            if (!spec || !spec->apply) {
                throw UsageError("unknown option " + name + " (set_mpi --help lists them)");
            }
            if (!spec->arg.empty()) {
                if (!hasInlineValue) {
                    if (i + 1 >= argc) {
                        throw UsageError("option " + name + " needs a value: " + spec->arg);
                    }
                    value = argv[++i];
                }
            } else if (hasInlineValue) {
                throw UsageError("option " + name + " takes no value");
            }
            spec->apply(options, name, value);
            given.push_back(spec->names);
        } else {
            if (!options.scene.scenePath.empty()) {
                throw UsageError("two scene files given: '" + options.scene.scenePath + "' and '" +
                                 arg + "'");
            }
            options.scene.scenePath = arg;
        }
    }
    if (options.scene.scenePath.empty()) {
        throw UsageError("no scene file given (usage: set_mpi SCENE.nff|SCENE.obj [options])");
    }
    if (!options.hitsPath.empty() && options.render.mode == Mode::kShade && !options.scene.spd) {
        throw UsageError("option --hits needs --mode primary, --mode secondary or --spd");
    }
    const RenderSettings& render = options.render;
    if (options.scene.spd && (render.cutoff > 0.0f || render.adaptive > 0.0f || render.spp > 1)) {
        throw UsageError("--spd traces every ray of the procedure: no --cutoff, --adaptive or "
                         "--spp (its pixels average their four corner rays)");
    }
    if (options.verifyEvery && (render.spp > 1 || render.adaptive > 0.0f)) {
        throw UsageError("--verify-every checks the one eye ray a grid point traces: not with "
                         "--spp or --adaptive");
    }
    if (!options.referenceExr.empty() && options.render.mode != Mode::kShade) {
        throw UsageError("--reference compares shaded images: not with --mode primary or secondary");
    }
    if (options.render.adaptive > 0.0f && options.render.spp < 5) {
        throw UsageError("--adaptive needs --spp 5 or more (it looks at 4 samples first)");
    }
    const bool cellStoreGiven =
        std::find(given.begin(), given.end(), "--cell-store") != given.end();
    if (cellStoreGiven && (options.cellStoreList || options.accel.set.cellStore != CellStore::kArray) &&
        options.accel.set.walk != SetWalk::kSlices) {
        throw UsageError("--cell-store list or quadtree shapes the slice walk's cells: add --walk "
                         "slices (the brick walk reads faces by box)");
    }
    if (options.accel.set.repeatCheck == RepeatCheck::kUnmark &&
        (options.accel.set.walk != SetWalk::kSlices || options.accel.kind != AccelKind::kSet)) {
        throw UsageError("--repeat-check unmark deletes tested objects from the slice walk's "
                         "lists: add --walk slices, with --accel set (the brick walk and packets "
                         "keep their mailboxes)");
    }
    if (options.cellStoreList) {
        for (const char* sizing : {"--cells", "--cell-size"}) {
            if (std::find(given.begin(), given.end(), sizing) != given.end()) {
                throw UsageError(std::string("--cell-store list is --cell-size count --cells 1: "
                                             "not with ") + sizing);
            }
        }
    }
    if ((options.accel.set.marking & kMarkNew) && options.accel.set.walk == SetWalk::kSlices) {
        throw UsageError("--marking new needs --walk bricks (the slices hold whole extents)");
    }
    if (options.dist.model == "here" && options.dist.modelCosts.size() < 7) {
        throw UsageError("--model here needs this machine's costs: --model-costs "
                         "T,S,H,V,M,B,P[,R[,E]] (scripts/check/model-check measures them)");
    }
    if (!options.dist.modelCosts.empty() && options.dist.model != "here") {
        throw UsageError("--model-costs goes with --model here");
    }
    if (options.dist.intersectTree > 1 && options.dist.scheme != Scheme::kRequests) {
        throw UsageError("--intersect-tree shares out the object lists a PU asks the AUs for: add "
                         "--scheme requests (the cached scheme's PUs walk their own bricks)");
    }
    if (options.dist.scheme == Scheme::kCached) {
        // These shape the object-list requests, which the cached scheme's PUs never make: an
        // option that would change nothing is a mistake worth naming.
        for (const char* requestsOnly : {"--cache-cells", "--controller", "--batch",
                                         "--in-flight", "--window", "--hot-slices",
                                         "--storage", "--k"}) {
            if (std::find(given.begin(), given.end(), requestsOnly) != given.end()) {
                throw UsageError(std::string(requestsOnly) +
                                 " shapes the PUs' object-list requests, and with --scheme "
                                 "cached (the default) they make none: add --scheme requests");
            }
        }
    }
    if (options.accel.maxMemoryBytes == 0) options.accel.maxMemoryBytes = DefaultMaxMemory();
    return ParseOutcome::kRun;
}

std::string HelpText() {
    std::ostringstream out;
    out << "set_mpi: an exact ray tracer built on the Slicing Extent Technique (SET)\n\n"
           "usage: set_mpi SCENE.nff|SCENE.obj [options]\n"
           "       mpirun -np N set_mpi SCENE [options]\n\n"
           "options (default in brackets):\n";
    for (const auto& s : Specs()) {
        std::string left = "  " + s.names + (s.arg.empty() ? "" : " " + s.arg);
        out << left;
        if (left.size() < 34) {
            out << std::string(34 - left.size(), ' ');
        } else {
            out << "\n" << std::string(34, ' ');
        }
        out << s.help;
        if (!s.defaultValue.empty()) out << " [" << s.defaultValue << "]";
        out << "\n";
    }
    out << "\nexit codes: 0 success, 1 run-time failure, 2 bad input or usage\n";
    return out.str();
}

std::string VersionText() {
#if defined(__clang__)
    const char* compiler = "clang++ ";  // whose __VERSION__ names itself ("Clang 14.0.6 ...")
#else
    const char* compiler = "g++ ";
#endif
    return std::string("set_mpi ") + SET_VERSION + " (commit " + SET_GIT_COMMIT + ", " +
           SET_BUILD_TYPE + " build, " + compiler + __VERSION__ + ")\n";
}

}  // namespace setmpi
