// The command line of set_mpi: one table of options, each with its default and help, from
// which both the parser and --help are made, so the two cannot drift apart.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/factory/accel_settings.h"
#include "common/image/exr_io.h"  // ExrCompression
#include "common/util/cpu_affinity.h"  // AvailableCores, --threads' default
#include "common/render/render_settings.h"
#include "common/scene/scene_settings.h"
#include "dist/dist_settings.h"

namespace setmpi {

// How the PNG preview writes the linear image (the EXR stays linear): as display values, as the
// SPD reference images show NFF colours, or sRGB-encoded.
enum class PreviewEncoding { kDisplay, kSrgb };

// Each layer's share of the command line is a settings struct of that layer, held here whole
// and filled by the parser, so the program hands a layer its struct and no layer below src/app
// sees the rest.
struct Options {
    SceneSettings scene;    // the scene file, its transform, size and camera and light overrides
    RenderSettings render;  // mode, samples, depth, threads (ResolveThreads sets their default)
    AccelSettings accel;    // the structure and its SET and octree options
    DistributedOptions dist;

    std::string outputExr;     // default: SCENE-STEM.exr in the current folder
    std::string previewPng;    // default: beside the EXR
    bool noPreview = false;    // --preview none
    bool cellStoreList = false;  // --cell-store list (an alias, checked against --cells)
    std::optional<PreviewEncoding> previewEncoding;  // unset: by scene kind (PreviewEncodingOf)
    std::string hitsPath;      // --hits
    std::string statsPath;     // --stats
    std::optional<std::pair<int, int>> tracePixel;  // print this pixel's walk and stop
    uint64_t verifyEvery = 0;  // --verify-every: brute force on every N-th eye ray (0: off)
    bool threadsGiven = false;  // --threads on the command line
    bool quiet = false;
    std::optional<bool> progress;  // unset: on when stderr is a terminal
    std::string referenceExr;  // --reference: report the image's error against this EXR
    FovConvention fov = FovConvention::kEdges;
    bool halfFloat = false;
    ExrCompression exrCompression = ExrCompression::kPiz;  // --exr-compression

    std::vector<std::string> argv;  // the command line as given, for the statistics
};

// What the command line asked for beyond a run.
enum class ParseOutcome { kRun, kHelp, kVersion };

// Parses argv; throws UsageError naming the option and what was expected.
ParseOutcome ParseOptions(int argc, const char* const* argv, Options& options);

// The default of --threads: a single process takes the cores available to it, as pbrt-v4
// does; a rank started by mpirun takes 1, since the ranks already share the cores.
void ResolveThreads(Options& options, bool underMpirun);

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
