#include "common/image/png_io.h"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "common/util/atomic_file.h"
#include "common/util/errors.h"

namespace setmpi {

namespace {

// libpng's simplified API reports errors in png_image::message instead of longjmp, so no C++
// frame is ever jumped over.
void WritePng(const std::string& path, int width, int height, int channels,
              const std::vector<uint8_t>& pixels) {
    if (width <= 0 || height <= 0)
        throw RuntimeFailure(path + ": cannot write a PNG image of " + std::to_string(width) +
                             "x" + std::to_string(height) + " pixels");
    const std::size_t expected =
        static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * channels;
    if (pixels.size() != expected)
        throw RuntimeFailure(path + ": PNG pixel data holds " + std::to_string(pixels.size()) +
                             " bytes, expected " + std::to_string(expected));

    AtomicFile file(path);
    std::FILE* f = std::fopen(file.TempPath().c_str(), "wb");
    if (!f)
        throw RuntimeFailure(path + ": cannot open '" + file.TempPath() +
                             "' for writing: " + std::strerror(errno));
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    image.width = static_cast<png_uint_32>(width);
    image.height = static_cast<png_uint_32>(height);
    image.format = channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
    // zlib's fastest level: several times faster than the default on large previews, the
    // file somewhat larger (the PNG is for people to look at; the EXR holds the image).
    image.flags = PNG_IMAGE_FLAG_FAST;
    const int ok = png_image_write_to_stdio(&image, f, 0, pixels.data(),
                                            static_cast<png_int_32>(width * channels), nullptr);
    std::string message = ok ? "" : image.message;
    png_image_free(&image);
    const bool flushed = std::fflush(f) == 0 && !std::ferror(f);
    const int flushErrno = errno;
    const bool closed = std::fclose(f) == 0;
    if (!ok) throw RuntimeFailure(path + ": cannot write PNG: " + message);
    if (!flushed || !closed)
        throw RuntimeFailure(path + ": cannot write PNG: " + std::strerror(flushErrno));
    file.Commit();
}

struct ControlPoints {
    uint8_t rgb[11][3];
};

// matplotlib's viridis and inferno sampled at u = 0, 0.1, ..., 1.
constexpr ControlPoints kViridis = {{{0x44, 0x01, 0x54},
                                     {0x48, 0x24, 0x75},
                                     {0x41, 0x44, 0x87},
                                     {0x35, 0x5f, 0x8d},
                                     {0x2a, 0x78, 0x8e},
                                     {0x21, 0x91, 0x8c},
                                     {0x22, 0xa8, 0x84},
                                     {0x44, 0xbf, 0x70},
                                     {0x7a, 0xd1, 0x51},
                                     {0xbd, 0xdf, 0x26},
                                     {0xfd, 0xe7, 0x25}}};
constexpr ControlPoints kInferno = {{{0x00, 0x00, 0x04},
                                     {0x16, 0x0b, 0x39},
                                     {0x42, 0x0a, 0x68},
                                     {0x6a, 0x17, 0x6e},
                                     {0x93, 0x26, 0x67},
                                     {0xbc, 0x37, 0x54},
                                     {0xdd, 0x51, 0x3a},
                                     {0xf3, 0x78, 0x19},
                                     {0xfc, 0xa5, 0x0a},
                                     {0xf6, 0xd7, 0x46},
                                     {0xfc, 0xff, 0xa4}}};

}  // namespace

void WritePngRgb(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
    WritePng(path, width, height, 3, rgb);
}

void WritePngGrey(const std::string& path, int width, int height,
                  const std::vector<uint8_t>& grey) {
    WritePng(path, width, height, 1, grey);
}

PngImage ReadPng(const std::string& path) {
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path.c_str())) {
        std::string message = image.message;
        png_image_free(&image);
        throw RuntimeFailure(path + ": cannot read PNG: " + message);
    }
    // Keep colour and alpha as in the file, 8 bits per sample.
    image.format &= PNG_FORMAT_FLAG_COLOR | PNG_FORMAT_FLAG_ALPHA;
    PngImage out;
    out.width = static_cast<int>(image.width);
    out.height = static_cast<int>(image.height);
    out.channels = static_cast<int>(PNG_IMAGE_SAMPLE_CHANNELS(image.format));
    out.data.resize(PNG_IMAGE_SIZE(image));
    if (!png_image_finish_read(&image, nullptr, out.data.data(), 0, nullptr)) {
        std::string message = image.message;
        png_image_free(&image);
        throw RuntimeFailure(path + ": cannot read PNG: " + message);
    }
    png_image_free(&image);
    return out;
}

float LinearToSrgb(float linear) {
    if (linear <= 0.0031308f) return 12.92f * linear;
    return 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

uint8_t LinearToSrgb8(float linear) {
    if (!(linear > 0.0f)) return 0;  // also NaN
    if (linear >= 1.0f) return 255;
    return static_cast<uint8_t>(std::lround(LinearToSrgb(linear) * 255.0f));
}

namespace {

// ToneMapSrgb8 and ToneMapDisplay8: `encode` turns a scaled value into a byte.
template <typename Encode>
std::vector<uint8_t> ToneMap8(const ImageF& image, float exposureStops, Encode encode) {
    const float scale = std::exp2(exposureStops);
    const int r = image.ChannelIndex("R"), g = image.ChannelIndex("G"),
              b = image.ChannelIndex("B");
    const bool rgb = r >= 0 && g >= 0 && b >= 0;
    std::vector<uint8_t> out(image.NumPixels() * 3, 0);
    if (image.channelNames.empty()) return out;
    const std::size_t n = image.channelNames.size();
    for (std::size_t i = 0; i < image.NumPixels(); ++i) {
        const float* p = image.data.data() + i * n;
        if (rgb) {
            out[3 * i + 0] = encode(p[r] * scale);
            out[3 * i + 1] = encode(p[g] * scale);
            out[3 * i + 2] = encode(p[b] * scale);
        } else {
            const uint8_t v = encode(p[0] * scale);
            out[3 * i + 0] = out[3 * i + 1] = out[3 * i + 2] = v;
        }
    }
    return out;
}

}  // namespace

std::vector<uint8_t> ToneMapSrgb8(const ImageF& image, float exposureStops) {
    return ToneMap8(image, exposureStops, LinearToSrgb8);
}

uint8_t LinearToDisplay8(float value) {
    if (!(value > 0.0f)) return 0;  // also NaN
    if (value >= 1.0f) return 255;
    return static_cast<uint8_t>(std::lround(value * 255.0f));
}

std::vector<uint8_t> ToneMapDisplay8(const ImageF& image, float exposureStops) {
    return ToneMap8(image, exposureStops, LinearToDisplay8);
}

std::array<uint8_t, 3> MapColor(float u, ColorMap map) {
    const ControlPoints& cp = map == ColorMap::Viridis ? kViridis : kInferno;
    if (!(u > 0.0f)) u = 0.0f;
    if (u > 1.0f) u = 1.0f;
    const float x = u * 10.0f;
    const int i = std::min(static_cast<int>(x), 9);
    const float f = x - static_cast<float>(i);
    std::array<uint8_t, 3> c{};
    for (int k = 0; k < 3; ++k) {
        const float v = (1.0f - f) * cp.rgb[i][k] + f * cp.rgb[i + 1][k];
        c[k] = static_cast<uint8_t>(std::lround(v));
    }
    return c;
}

std::vector<uint8_t> HeatMapRgb8(const std::vector<float>& values, const HeatMapOptions& options) {
    float lo = options.lo, hi = options.hi;
    if (!(lo < hi)) {
        lo = std::numeric_limits<float>::infinity();
        hi = -std::numeric_limits<float>::infinity();
        for (float v : values) {
            if (!std::isfinite(v)) continue;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        if (!(lo <= hi)) lo = hi = 0.0f;  // no finite value at all
    }
    const double span = static_cast<double>(hi) - lo;
    const double logSpan = std::log1p(span);
    std::vector<uint8_t> out(values.size() * 3);
    for (std::size_t i = 0; i < values.size(); ++i) {
        const float v = values[i];
        double u = 0.0;
        if (std::isfinite(v) && span > 0.0) {
            const double d = std::max(0.0, static_cast<double>(v) - lo);
            u = options.logScale ? std::log1p(d) / logSpan : d / span;
        }
        const auto c = MapColor(static_cast<float>(u), options.map);
        std::copy(c.begin(), c.end(), out.begin() + static_cast<std::ptrdiff_t>(3 * i));
    }
    return out;
}

}  // namespace setmpi
