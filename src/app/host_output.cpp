#include "app/host_output.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "common/image/exr_io.h"
#include "common/util/cpu_affinity.h"
#include "common/image/hits_io.h"
#include "common/image/image.h"
#include "common/util/json_writer.h"
#include "common/image/png_io.h"
#include "set_git_commit.h"

namespace setmpi {

std::string DefaultExrPath(const std::string& scenePath) {
    return std::filesystem::path(scenePath).stem().string() + ".exr";
}

std::string DefaultPreviewPath(const std::string& exrPath) {
    std::filesystem::path p(exrPath);
    p.replace_extension(".png");
    return p.string();
}

namespace {

ExrAttributes HeaderAttributes(const RunReport& report) {
    ExrAttributes a;
    std::string cmd;
    for (const auto& s : report.argv) cmd += (cmd.empty() ? "" : " ") + s;
    a.emplace_back("set_mpi.scene", report.scene);
    a.emplace_back("set_mpi.command_line", cmd);
    a.emplace_back("set_mpi.accel", report.accel);
    a.emplace_back("set_mpi.version", std::string(SET_VERSION) + " (" + SET_GIT_COMMIT + ")");
    a.emplace_back("set_mpi.rays.primary", std::to_string(report.stats.eye.rays));
    a.emplace_back("set_mpi.rays.shadow", std::to_string(report.stats.shadow.rays));
    a.emplace_back("set_mpi.rays.secondary", std::to_string(report.stats.secondary.rays));
    a.emplace_back("set_mpi.rays.total", std::to_string(report.stats.Total().rays));
    return a;
}


const char* const kCostNames[3] = {"cost.tests", "cost.steps", "cost.candidates"};

// --aov cost: the three cost channels after the image's own, and a heat map of each beside
// the preview (NAME-cost-tests.png, ...).
void AddCost(ImageF& img, int first, const std::vector<Vec3>& cost, const std::string& pngPath,
             std::vector<std::string>& written) {
    std::filesystem::path stem(pngPath);
    stem.replace_extension();
    for (int c = 0; c < 3; ++c) {
        std::vector<float> values(cost.size());
        for (size_t k = 0; k < cost.size(); ++k) {
            values[k] = cost[k][c];
            img.Set(int(k % size_t(img.width)), int(k / size_t(img.width)), first + c, values[k]);
        }
        if (pngPath.empty()) continue;  // --preview none
        const std::string name = kCostNames[c] + 5;  // without "cost."
        const std::string path = stem.string() + "-cost-" + name + ".png";
        HeatMapOptions heat;
        heat.logScale = true;  // counts span decades: one hot pixel must not wash out the rest
        WritePngRgb(path, img.width, img.height, HeatMapRgb8(values, heat));
        written.push_back(path);
    }
}

std::vector<std::string> Channels(std::vector<std::string> names, bool cost, bool au) {
    if (cost) names.insert(names.end(), std::begin(kCostNames), std::end(kCostNames));
    if (cost && au) names.push_back("cost.au");
    return names;
}

// The distributed run's "cost.au" channel: which AU sent each pixel's first object list (on
// the SPD corner grid, the pixel's top-left corner's), and a map of it beside the preview.
void AddFirstAu(ImageF& img, int channel, const FrameBuffers& b,
                const std::string& pngPath, std::vector<std::string>& written) {
    std::vector<float> values(img.NumPixels());
    for (int y = 0; y < img.height; ++y) {
        for (int x = 0; x < img.width; ++x) {
            const size_t k = size_t(y) * size_t(b.gridWidth) + size_t(x);
            values[size_t(y) * size_t(img.width) + size_t(x)] = float(b.firstAu[k]);
            img.Set(x, y, channel, float(b.firstAu[k]));
        }
    }
    if (pngPath.empty()) return;  // --preview none
    std::filesystem::path stem(pngPath);
    stem.replace_extension();
    const std::string path = stem.string() + "-cost-au.png";
    WritePngRgb(path, img.width, img.height, HeatMapRgb8(values, HeatMapOptions{}));
    written.push_back(path);
}

// The threads that compress the EXR: the run's --threads; in a distributed run the cores of
// the host's node, whose ranks have all finished tracing by then (the host may have been
// bound to one of them).
int ExrThreads(const Options& options, const RunReport& report) {
    if (report.ranks > 1) return std::clamp(WidenToAllCores(), 1, 8);
    return std::max(1, options.render.threads);
}

void WriteAll(const Options& options, const FrameSpec& frame, const FrameBuffers& buffers,
              const RunReport& report, std::vector<std::string>& written) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string exrPath =
        options.outputExr.empty() ? DefaultExrPath(options.scene.scenePath) : options.outputExr;
    // Empty with --preview none: no PNG is written.
    const std::string pngPath = options.noPreview            ? std::string()
                                : options.previewPng.empty() ? DefaultPreviewPath(exrPath)
                                                             : options.previewPng;
    const ExrPixelType type = options.halfFloat ? ExrPixelType::Half : ExrPixelType::Float;

    if (options.render.mode == Mode::kPrimary) {
        // Depth and the cosine between ray and normal, on the ray grid.
        const int w = buffers.gridWidth, h = buffers.gridHeight;
        const bool au = options.render.aovCost && !buffers.firstAu.empty();
        ImageF img(w, h, Channels({"R", "G", "B", "Z"}, options.render.aovCost, au));
        std::vector<uint8_t> grey(size_t(w) * size_t(h));
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const size_t k = size_t(y) * size_t(w) + size_t(x);
                const float c = buffers.cosine[k];
                img.Set(x, y, 0, c);
                img.Set(x, y, 1, c);
                img.Set(x, y, 2, c);
                img.Set(x, y, 3, buffers.t[k]);
                grey[k] = buffers.ids[k] < 0 ? 0 : uint8_t(24 + 231.0f * c + 0.5f);
            }
        }
        std::vector<ExrPixelType> types = {type, type, type, ExrPixelType::Float};
        if (options.render.aovCost) {
            AddCost(img, 4, buffers.cost, pngPath, written);
            types.insert(types.end(), 3, ExrPixelType::Float);
            if (au) {
                AddFirstAu(img, 7, buffers, pngPath, written);
                types.push_back(ExrPixelType::Float);
            }
        }
        WriteExr(exrPath, img, types, HeaderAttributes(report), ExrThreads(options, report),
                 options.exrCompression);
        written.push_back(exrPath);
        if (!pngPath.empty()) {
            WritePngGrey(pngPath, w, h, grey);
            written.push_back(pngPath);
        }
    } else {
        const bool cost = options.render.aovCost;
        const bool au = cost && !buffers.firstAu.empty();
        ImageF img(frame.width, frame.height, Channels({"R", "G", "B"}, cost, au));
        ResolvePixelsInto(frame, buffers.color, img.data.data(), size_t(img.NumChannels()));
        std::vector<ExrPixelType> types(3, type);
        if (options.render.aovCost) {
            AddCost(img, 3, ResolvePixels(frame, buffers.cost), pngPath, written);
            types.insert(types.end(), 3, ExrPixelType::Float);
            if (au) {
                AddFirstAu(img, 6, buffers, pngPath, written);
                types.push_back(ExrPixelType::Float);
            }
        }
        WriteExr(exrPath, img, types, HeaderAttributes(report), ExrThreads(options, report),
                 options.exrCompression);
        written.push_back(exrPath);
        if (!pngPath.empty()) {
            const bool srgb = PreviewEncodingOf(options) == PreviewEncoding::kSrgb;
            WritePngRgb(pngPath, frame.width, frame.height,
                        srgb ? ToneMapSrgb8(img) : ToneMapDisplay8(img));
            written.push_back(pngPath);
        }
    }

    if (!options.hitsPath.empty()) {
        HitMap hits(buffers.gridWidth, buffers.gridHeight);
        hits.ids = buffers.ids;
        hits.t = buffers.t;
        WriteHits(options.hitsPath, hits);
        written.push_back(options.hitsPath);
    }
    if (!options.statsPath.empty()) {
        RunReport withOutput = report;
        withOutput.outputSeconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        WriteJsonFile(options.statsPath, StatsJson(withOutput));
        written.push_back(options.statsPath);
    }
}

}  // namespace

std::vector<std::string> WriteRunOutputs(const Options& options, const FrameSpec& frame,
                                         const FrameBuffers& buffers, const RunReport& report) {
    std::vector<std::string> written;
    try {
        WriteAll(options, frame, buffers, report, written);
    } catch (...) {
        // A run that fails half-way leaves none of its outputs behind (interface.md).
        for (const std::string& p : written) std::filesystem::remove(p);
        throw;
    }
    return written;
}

}  // namespace setmpi
