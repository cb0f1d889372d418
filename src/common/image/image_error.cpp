#include "common/image/image_error.h"

#include <algorithm>
#include <cmath>

#include "common/util/errors.h"

namespace setmpi {

ImageError CompareRgb(const std::vector<Vec3>& pixels, int width, int height,
                      const ExrImage& reference, const std::string& path) {
    const ImageF& ref = reference.image;
    if (ref.width != width || ref.height != height) {
        throw UsageError("reference " + path + " is " + std::to_string(ref.width) + "x" +
                         std::to_string(ref.height) + ", the image " + std::to_string(width) +
                         "x" + std::to_string(height) + ": render both with the same --res");
    }
    int channel[3];
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        channel[c] = ref.ChannelIndex(names[c]);
        if (channel[c] < 0) {
            throw UsageError("reference " + path + " has no channel " + names[c]);
        }
    }
    double sum = 0.0, maxAbs = 0.0;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const Vec3& p = pixels[size_t(y) * size_t(width) + size_t(x)];
            for (int c = 0; c < 3; ++c) {
                const double d = double(p[c]) - double(ref.Get(x, y, channel[c]));
                sum += d * d;
                maxAbs = std::max(maxAbs, std::abs(d));
            }
        }
    }
    ImageError e;
    const double mse = sum / std::max(1.0, 3.0 * double(width) * double(height));
    e.rmse = std::sqrt(mse);
    e.maxAbs = maxAbs;
    e.psnrDb = mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : 999.0;
    return e;
}

}  // namespace setmpi
