// The host's outputs of a run: the EXR image with its PNG preview, the hit map and the
// statistics JSON. Each file is written to a temporary name and renamed, so a failed run
// leaves none half-written.
#pragma once

#include <string>

#include "app/options.h"
#include "common/render/render.h"
#include "common/report/run_report.h"

namespace setmpi {

// SCENE-STEM.exr in the current folder.
std::string DefaultExrPath(const std::string& scenePath);
// The preview beside the EXR: same stem, .png.
std::string DefaultPreviewPath(const std::string& exrPath);

// Writes every output the options ask for; returns the paths written.
std::vector<std::string> WriteRunOutputs(const Options& options, const FrameSpec& frame,
                                         const FrameBuffers& buffers, const RunReport& report);

}  // namespace setmpi
