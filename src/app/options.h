// The command line of set_mpi: one table of options, each with its default and help, from
// which both the parser and --help are made, so the two cannot drift apart.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/factory/accel_settings.h"
#include "common/geometry/build_options.h"
#include "common/geometry/geometry.h"
#include "common/render/render_settings.h"
#include "common/scene/scene_settings.h"
#include "common/set/set_options.h"
#include "dist/dist_settings.h"

namespace setmpi {

struct Options {
    std::string scenePath;
    std::string outputExr;     // default: SCENE-STEM.exr in the current folder
    std::string previewPng;    // default: beside the EXR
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
    int threads = 1;
    bool quiet = false;
    std::optional<bool> progress;  // unset: on when stderr is a terminal
    int maxDepth = 5;
    float cutoff = 0.0f;    // --cutoff: adaptive tree depth (0: off)
    bool aovCost = false;
    std::string referenceExr;  // --reference: report the image's error against this EXR
    double scale = 1.0;        // --scale: the whole scene scaled at load (stress tests)
    DVec3 translate{0.0};      // --translate: then moved   // --aov cost: cost channels in the EXR, heat maps beside it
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

std::string HelpText();
std::string VersionText();

// The default of --max-memory: a share of the machine's physical memory.
uint64_t DefaultMaxMemory();

// "12G", "512M", "1000000" -> bytes; throws UsageError.
uint64_t ParseByteSize(const std::string& option, const std::string& value);

const char* AccelName(AccelKind a);

}  // namespace setmpi
