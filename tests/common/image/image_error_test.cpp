// --reference: the error measures against an independent computation, and the size check.
#include <gtest/gtest.h>

#include <cmath>

#include "common/util/errors.h"
#include "common/image/image_error.h"

namespace setmpi {
namespace {

ExrImage Reference(int w, int h, float value) {
    ExrImage r;
    r.image = ImageF(w, h, {"B", "G", "R"}, value);  // the order ReadExr returns
    return r;
}

TEST(ImageError, RmseMaxAndPsnrOfAKnownDifference) {
    const int w = 4, h = 2;
    ExrImage ref = Reference(w, h, 0.5f);
    std::vector<Vec3> pixels(size_t(w * h), Vec3(0.5f));
    pixels[3] = Vec3(0.9f, 0.5f, 0.5f);  // the red channel of one pixel off by 0.4
    const ImageError e = CompareRgb(pixels, w, h, ref, "ref.exr");
    const double mse = 0.4 * 0.4 / (3.0 * w * h);
    EXPECT_NEAR(e.rmse, std::sqrt(mse), 1e-6);
    EXPECT_NEAR(e.maxAbs, 0.4, 1e-6);
    EXPECT_NEAR(e.psnrDb, 10.0 * std::log10(1.0 / mse), 1e-4);
    // Channels are matched by name, not by position: R of the image against R of the file.
    ref.image.Set(3, 0, 2, 0.9f);  // "R" is the third channel of the reference
    EXPECT_EQ(CompareRgb(pixels, w, h, ref, "ref.exr").rmse, 0.0);
}

TEST(ImageError, EqualImagesAndBadReferences) {
    const ExrImage ref = Reference(3, 3, 0.25f);
    const std::vector<Vec3> pixels(9, Vec3(0.25f));
    EXPECT_EQ(CompareRgb(pixels, 3, 3, ref, "r.exr").psnrDb, 999.0);
    EXPECT_THROW(CompareRgb(std::vector<Vec3>(4, Vec3(0.0f)), 2, 2, ref, "r.exr"), UsageError);
    ExrImage grey;
    grey.image = ImageF(3, 3, {"Y"});
    EXPECT_THROW(CompareRgb(pixels, 3, 3, grey, "grey.exr"), UsageError);
}

}  // namespace
}  // namespace setmpi
