// The command line of set_mpi: one table of options, each with its default and help, from
// which both the parser and --help are made, so the two cannot drift apart.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"
#include "common/set/structure.h"
#include "dist/slice_storage.h"

namespace setmpi {

// The normal of the SPD shadow-ray test on transmitters (render/render.cpp).
enum class ShadowNormal { kFacing, kOutward };

// kSecondary is a traversal workload of rays born inside the scene: per pixel, the eye ray,
// then from its hit one ray in a random direction (into the normal's hemisphere) and one
// shadow ray per light.
enum class Mode { kShade, kPrimary, kSecondary };
enum class AccelKind { kSet, kOctree, kClassical };
enum class FovConvention { kEdges, kCenters };
// How the PNG preview writes the linear image (the EXR stays linear): as display values, as the
// SPD reference images show NFF colours, or sRGB-encoded.
enum class PreviewEncoding { kDisplay, kSrgb };

// The distributed run (issue 5, dissertation 8.3): how the ranks of `mpirun -np N` share the
// work. Ignored by a single process, which is host, PU and AU at once.
enum class Roles { kSplit, kMerged };
enum class Schedule { kOnDemand, kRoundRobin };
enum class Controller { kReplicated, kHost, kRank };
enum class Topology { kHypercube, kFull };
enum class FaultKind { kNone, kKill, kHang };

struct DistributedOptions {
    Roles roles = Roles::kSplit;
    int aus = 0;  // --au: AUs in split mode; 0: one per 8 ranks (at least 1)
    StorageScheme storage = StorageScheme::kConsecutive;
    int k = 1;
    Schedule schedule = Schedule::kOnDemand;
    Controller controller = Controller::kReplicated;
    Topology topology = Topology::kHypercube;
    // Most object-list requests (and answers) in one message. A PU sends a batch as soon as it
    // is full, so the AU starts on it while the PU runs its other trees: 4096 made a PU send
    // once a round and wait (np 4 1.3x slower; docs/bench-mpi-batch.md).
    int batch = 512;
    // Start rays a PU traces at once: 4096 since the PUs prefetch their next trees, which
    // halves the CPU spent waiting at the wall time of 2048 (docs/bench-mpi-inflight.md).
    int inFlight = 4096;
    int cacheCells = 0;    // PU cache of received object lists (0: the pure request scheme)
    int hotSlices = 0;     // --hot-slices N: AUs count candidates per slice; report the N hottest
    float firstWindow = 0.5f;
    double timeoutSeconds = 120.0;  // watchdog: no message for this long while waiting
    // A waiting rank's sleeps: 50-500 us since the PUs got faster (prefetching) and waited
    // more, up to 11% of the CPU at 30-300 (docs/bench-mpi-backoff.md).
    int backoffMinUs = 50, backoffMaxUs = 500;
    FaultKind fault = FaultKind::kNone;
    int faultRank = -1;
    uint64_t faultAfterSends = 0;
    std::string model;  // --model: ipsc1, ipsc2, ipsc860 or here (empty: none)
    std::vector<double> modelCosts;  // --model-costs for here: test, step, shade, serve, message, byte, hop (s)
};

struct LightOverride {
    DVec3 position{0.0};
    Vec3 color{1.0f};
    bool hasColor = false;
};

struct Options {
    std::string scenePath;
    std::string outputExr;     // default: SCENE-STEM.exr in the current folder
    std::string previewPng;    // default: beside the EXR
    std::optional<PreviewEncoding> previewEncoding;  // unset: by scene kind (PreviewEncodingOf)
    std::string hitsPath;      // --hits
    std::string statsPath;     // --stats
    std::optional<int> width, height;
    int spp = 1;
    bool spd = false;
    Mode mode = Mode::kShade;
    AccelKind accel = AccelKind::kSet;
    int cellsX = 0, cellsY = 0;  // 0: chosen by the structure
    CellSizing cellSizing = CellSizing::kVarying;
    SetWalk setWalk = SetWalk::kBricks;
    BrickGrid brickGrid = BrickGrid::kAuto;
    uint8_t marking = 0;  // SET markings beyond cubical extents (set/marks.h)
    bool blankBypass = true;  // SET 5.5.3
    bool packets = kPacketsByDefault;  // SET brick walk: eye and shadow rays by 4 x 4 tiles
    bool columnSkip = true;   // SET column index
    std::optional<std::pair<int, int>> tracePixel;  // print this pixel's walk and stop
    uint64_t seed = 1;
    int threads = 1;  // ResolveThreads sets the default of a run
    bool threadsGiven = false;  // --threads on the command line
    bool quiet = false;
    std::optional<bool> progress;  // unset: on when stderr is a terminal
    int maxDepth = 5;
    float cutoff = 0.0f;    // --cutoff: adaptive tree depth (0: off)
    bool aovCost = false;
    std::string referenceExr;  // --reference: report the image's error against this EXR
    double scale = 1.0;        // --scale: the whole scene scaled at load (stress tests)
    DVec3 translate{0.0};      // --translate: then moved
    float adaptive = 0.0f;  // --adaptive: sample spread below which a pixel stops (0: off)
    ShadowNormal shadowNormal = ShadowNormal::kFacing;
    TwoSided twoSided = TwoSided::kNone;
    FovConvention fov = FovConvention::kEdges;
    bool halfFloat = false;

    // Octree (Glassner 1984).
    int octreeHeight = 10;
    int octreeBucket = 8;
    double octreeMinVoxel = 1e-4;  // fraction of the root cube's edge

    // Camera and light overrides, for framing OBJ meshes without editing files.
    std::optional<DVec3> from, at, up;
    std::optional<double> angle;
    std::vector<LightOverride> lights;

    DistributedOptions dist;

    uint64_t maxMemoryBytes = 0;  // 0: the default share of the machine's memory
    std::vector<std::string> argv;  // the command line as given, for the statistics
};

// What the command line asked for beyond a run.
enum class ParseOutcome { kRun, kHelp, kVersion };

// Parses argv; throws UsageError naming the option and what was expected.
ParseOutcome ParseOptions(int argc, const char* const* argv, Options& options);

// The default of --threads: a single process takes the cores available to it, as pbrt-v4
// does; a rank started by mpirun takes 1, since the ranks already share the cores.
void ResolveThreads(Options& options, bool underMpirun);
// The cores this process may run on (its affinity mask), at least 1.
int AvailableCores();

// The preview encoding asked for, else display for NFF scenes and sRGB for OBJ meshes.
PreviewEncoding PreviewEncodingOf(const Options& options);

std::string HelpText();
std::string VersionText();

// The default of --max-memory: a share of the machine's physical memory.
uint64_t DefaultMaxMemory();

// "12G", "512M", "1000000" -> bytes; throws UsageError.
uint64_t ParseByteSize(const std::string& option, const std::string& value);

const char* AccelName(AccelKind a);

}  // namespace setmpi
