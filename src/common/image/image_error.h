// The error of a rendered image against a reference image (--reference), for the run-time
// against error benchmark (scripts/bench/bench-error).
#pragma once

#include <string>
#include <vector>

#include "common/image/exr_io.h"
#include "common/geometry/geometry.h"

namespace setmpi {

struct ImageError {
    double rmse = 0.0;     // over every channel of every pixel, linear RGB
    double maxAbs = 0.0;   // the largest absolute channel difference
    double psnrDb = 0.0;   // 10 log10(1 / mse): peak 1 (linear); +inf (written 999) if equal
};

// Pixels row-major, width x height; `reference` must have R, G and B of that size (throws
// UsageError naming `path` otherwise).
ImageError CompareRgb(const std::vector<Vec3>& pixels, int width, int height,
                      const ExrImage& reference, const std::string& path);

}  // namespace setmpi
