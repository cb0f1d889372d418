// Tests of the command line (src/app/options.cpp): defaults,
// each kind of option, usage errors that name the option, --help, and the run defaults
// (--threads, --preview-encoding) the parser leaves to the program.
#include "app/options.h"

#include <gtest/gtest.h>

#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "common/util/errors.h"

namespace setmpi {
namespace {

// Parses "set_mpi" followed by `args`.
Options Parse(std::initializer_list<std::string> args, ParseOutcome* outcome = nullptr) {
    std::vector<std::string> words{"set_mpi"};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<const char*> argv;
    for (const auto& w : words) argv.push_back(w.c_str());
    Options o;
    const ParseOutcome out = ParseOptions(int(argv.size()), argv.data(), o);
    if (outcome) *outcome = out;
    return o;
}

// The UsageError message of parsing `args` (fails the test if none is thrown).
std::string UsageMessage(std::initializer_list<std::string> args) {
    try {
        Parse(args);
    } catch (const UsageError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no UsageError";
    return "";
}

TEST(Options, Defaults) {
    const Options o = Parse({"scene.nff"});
    EXPECT_EQ(o.scene.scenePath, "scene.nff");
    EXPECT_TRUE(o.outputExr.empty());
    EXPECT_FALSE(o.scene.width.has_value());
    EXPECT_EQ(o.render.spp, 1);
    EXPECT_FALSE(o.scene.spd);
    EXPECT_EQ(o.render.mode, Mode::kShade);
    EXPECT_EQ(o.accel.kind, AccelKind::kSet);
    EXPECT_EQ(o.fov, FovConvention::kEdges);
    EXPECT_EQ(o.render.maxDepth, 5);
    EXPECT_EQ(o.render.seed, 1u);
    EXPECT_FALSE(o.threadsGiven);
    EXPECT_FALSE(o.previewEncoding.has_value());
    EXPECT_EQ(o.dist.batch, 512);
    EXPECT_EQ(o.dist.backoffMinUs, 50);
    EXPECT_EQ(o.dist.backoffMaxUs, 500);
    EXPECT_GT(o.accel.maxMemoryBytes, 0u);
    EXPECT_EQ(o.argv.size(), 2u);
}

TEST(Options, EachKind) {
    const Options o = Parse({"s.nff", "-o", "x.exr", "--res", "64x32", "--spp=4", "--half",
                             "--mode", "primary", "--accel", "octree", "--translate", "1,2,3",
                             "--scale", "0.5", "--light", "1,2,3,0.5,0.5,0.5", "-q",
                             "--max-memory", "512M", "--no-blank-bypass",
                             "--exr-compression", "none"});
    EXPECT_EQ(o.outputExr, "x.exr");  // a path
    EXPECT_EQ(*o.scene.width, 64);          // WxH
    EXPECT_EQ(*o.scene.height, 32);
    EXPECT_EQ(o.render.spp, 4);  // an integer, written --name=value
    EXPECT_TRUE(o.halfFloat);  // a flag
    EXPECT_EQ(o.render.mode, Mode::kPrimary);     // a choice
    EXPECT_EQ(o.accel.kind, AccelKind::kOctree);
    EXPECT_EQ(o.scene.translate, DVec3(1.0, 2.0, 3.0));  // a vector
    EXPECT_EQ(o.scene.scale, 0.5);                       // a number
    ASSERT_EQ(o.scene.lights.size(), 1u);                // a repeatable list
    EXPECT_TRUE(o.scene.lights[0].hasColor);
    EXPECT_TRUE(o.quiet);
    EXPECT_EQ(o.accel.maxMemoryBytes, 512ull << 20);  // a size
    EXPECT_FALSE(o.accel.set.blankBypass);
    EXPECT_EQ(o.exrCompression, ExrCompression::kNone);
}

TEST(Options, HelpAndVersionWinOverTheRest) {
    ParseOutcome out;
    Parse({"--help", "--spp", "0"}, &out);  // parsing stops at --help
    EXPECT_EQ(out, ParseOutcome::kHelp);
    Parse({"--version"}, &out);
    EXPECT_EQ(out, ParseOutcome::kVersion);
}

TEST(Options, BadValuesNameTheOption) {
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"s.nff", "--spp", "0"}, "--spp"},
        {{"s.nff", "--res", "64"}, "--res"},
        {{"s.nff", "--mode", "fast"}, "--mode"},
        {{"s.nff", "--threads", "0"}, "--threads"},
        {{"s.nff", "--translate", "1,2"}, "--translate"},
        {{"s.nff", "--scale", "nan"}, "--scale"},
        {{"s.nff", "--max-memory", "lots"}, "--max-memory"},
        {{"s.nff", "--fov", "middle"}, "--fov"},
        {{"s.nff", "--preview-encoding", "gamma"}, "--preview-encoding"},
        {{"s.nff", "--bogus"}, "--bogus"},
        {{"s.nff", "--stats"}, "--stats"},
        {{"s.nff", "--spd=yes"}, "--spd"},
    };
    for (const auto& [args, option] : cases) {
        std::vector<const char*> argv{"set_mpi"};
        for (const auto& a : args) argv.push_back(a.c_str());
        Options o;
        try {
            ParseOptions(int(argv.size()), argv.data(), o);
            ADD_FAILURE() << option << ": no UsageError";
        } catch (const UsageError& e) {
            EXPECT_NE(std::string(e.what()).find(option), std::string::npos)
                << option << ": " << e.what();
        }
    }
}

TEST(Options, SchemeAndTheRequestSchemesOptions) {
    EXPECT_EQ(Parse({"s.nff"}).dist.scheme, Scheme::kCached);
    EXPECT_EQ(Parse({"s.nff", "--scheme", "requests"}).dist.scheme, Scheme::kRequests);
    EXPECT_NE(UsageMessage({"s.nff", "--scheme", "pure"}).find("cached or requests"),
              std::string::npos);
    // The request scheme's own options say so under the cached one, and pass with requests.
    for (const char* option : {"--cache-cells", "--controller", "--batch", "--in-flight",
                               "--window", "--hot-slices", "--storage", "--k"}) {
        const std::string value = std::string(option) == "--controller" ? "host"
                                  : std::string(option) == "--storage" ? "interleaved"
                                  : std::string(option) == "--window"  ? "0.25"
                                                                       : "3";
        const std::string message = UsageMessage({"s.nff", option, value});
        EXPECT_NE(message.find(option), std::string::npos) << message;
        EXPECT_NE(message.find("--scheme requests"), std::string::npos) << message;
        EXPECT_EQ(Parse({"s.nff", "--scheme", "requests", option, value}).dist.scheme,
                  Scheme::kRequests);
    }
}

TEST(Options, NodeMemoryPresetsAndSizes) {
    EXPECT_EQ(Parse({"s.nff"}).dist.nodeMemoryBytes, 0u);
    EXPECT_EQ(Parse({"s.nff", "--node-memory", "ipsc1"}).dist.nodeMemoryBytes, 512u << 10);
    EXPECT_EQ(Parse({"s.nff", "--node-memory", "ipsc2"}).dist.nodeMemoryBytes, 4u << 20);
    EXPECT_EQ(Parse({"s.nff", "--node-memory", "ipsc860"}).dist.nodeMemoryBytes, 8u << 20);
    EXPECT_EQ(Parse({"s.nff", "--node-memory", "ipsc860"}).dist.nodeMemoryName, "ipsc860");
    const Options sized = Parse({"s.nff", "--node-memory", "ipsc1", "--node-memory", "3M"});
    EXPECT_EQ(sized.dist.nodeMemoryBytes, 3u << 20);
    EXPECT_EQ(sized.dist.nodeMemoryName, "");
    EXPECT_NE(UsageMessage({"s.nff", "--node-memory", "ipsc3"}).find("--node-memory"),
              std::string::npos);
}

TEST(Options, ImpossibleCombinations) {
    EXPECT_NE(UsageMessage({}).find("no scene file"), std::string::npos);
    EXPECT_NE(UsageMessage({"a.nff", "b.nff"}).find("two scene files"), std::string::npos);
    EXPECT_NE(UsageMessage({"a.nff", "--hits", "h.bin"}).find("--hits"), std::string::npos);
    EXPECT_NE(UsageMessage({"a.nff", "--spd", "--spp", "4"}).find("--spd"), std::string::npos);
}

// Every option --help shows parses (no "unknown option"), and the options of issue 16 are there.
TEST(Options, HelpListsEveryOption) {
    const std::string help = HelpText();
    std::istringstream lines(help);
    std::string line;
    int nOptions = 0;
    while (std::getline(lines, line)) {
        if (line.rfind("  -", 0) != 0) continue;
        std::istringstream words(line);
        std::string name;
        while (words >> name && name[0] == '-') {
            if (name.back() == ',') name.pop_back();
            if (name == "-h" || name == "--help" || name == "--version") break;
            ++nOptions;
            // The option alone, without its value: at worst "needs a value", never "unknown".
            std::vector<const char*> argv{"set_mpi", "s.nff", name.c_str()};
            Options o;
            try {
                ParseOptions(int(argv.size()), argv.data(), o);
            } catch (const UsageError& e) {
                EXPECT_EQ(std::string(e.what()).find("unknown option"), std::string::npos)
                    << e.what();
            }
            break;  // the second word is the argument or the next name
        }
    }
    EXPECT_GT(nOptions, 50);
    for (const char* name : {"--fov", "--preview", "--preview-encoding", "--threads", "--spd",
                             "--translate", "--backoff", "--fault", "--timeout"}) {
        EXPECT_NE(help.find(std::string("  ") + name + " "), std::string::npos) << name;
    }
    EXPECT_NE(help.find("1 per rank under mpirun"), std::string::npos);
    EXPECT_NE(help.find("centres of its top and bottom pixel rows"), std::string::npos);
}

TEST(Options, FovCenters) {
    EXPECT_EQ(Parse({"s.nff", "--fov", "centers"}).fov, FovConvention::kCenters);
    EXPECT_EQ(Parse({"s.nff", "--fov", "edges"}).fov, FovConvention::kEdges);
}

TEST(Options, PreviewEncodingByScene) {
    EXPECT_EQ(PreviewEncodingOf(Parse({"s.nff"})), PreviewEncoding::kDisplay);
    EXPECT_EQ(PreviewEncodingOf(Parse({"dir/S.NFF"})), PreviewEncoding::kDisplay);
    EXPECT_EQ(PreviewEncodingOf(Parse({"mesh.obj"})), PreviewEncoding::kSrgb);
    EXPECT_EQ(PreviewEncodingOf(Parse({"dir/Mesh.OBJ"})), PreviewEncoding::kSrgb);
    EXPECT_EQ(PreviewEncodingOf(Parse({"mesh.obj", "--preview-encoding", "display"})),
              PreviewEncoding::kDisplay);
    EXPECT_EQ(PreviewEncodingOf(Parse({"s.nff", "--preview-encoding", "srgb"})),
              PreviewEncoding::kSrgb);
}

TEST(Options, ThreadsDefault) {
    Options single = Parse({"s.nff"});
    ResolveThreads(single, false);
    EXPECT_EQ(single.render.threads, AvailableCores());
    EXPECT_GE(single.render.threads, 1);

    Options rank = Parse({"s.nff"});
    ResolveThreads(rank, true);
    EXPECT_EQ(rank.render.threads, 1);

    for (bool underMpirun : {false, true}) {
        Options given = Parse({"s.nff", "--threads", "3"});
        ResolveThreads(given, underMpirun);
        EXPECT_EQ(given.render.threads, 3);
    }
}

}  // namespace
}  // namespace setmpi
