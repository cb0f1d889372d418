// 8-bit PNG output for people to look at: the tone-mapped preview of a render and heat maps of
// per-pixel cost. Numbers that matter go to EXR and JSON; PNG is only a picture.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/image/image.h"

namespace setmpi {

// Writes 8-bit sRGB PNGs through an AtomicFile; `rgb` holds width*height*3 bytes (grey:
// width*height), row 0 at the top. Throws RuntimeFailure "path: ..." (nothing left at path).
void WritePngRgb(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);
void WritePngGrey(const std::string& path, int width, int height,
                  const std::vector<uint8_t>& grey);

// A decoded PNG: 8 bits per sample, channels 1 (grey), 2 (grey+alpha), 3 (RGB) or 4 (RGBA) as
// in the file; interleaved, row 0 at the top.
struct PngImage {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<uint8_t> data;
};
// Throws RuntimeFailure "path: ..." on a missing or malformed file.
PngImage ReadPng(const std::string& path);

// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
float LinearToSrgb(float linear);
// Clamp to [0, 1] (NaN gives 0), sRGB encode, round to the nearest of 0..255.
uint8_t LinearToSrgb8(float linear);

// Tone maps a linear image to interleaved sRGB bytes (width*height*3): every value scaled by
// 2^exposureStops, then LinearToSrgb8. Takes channels "R", "G", "B" when all are present;
// otherwise the first channel as grey on all three.
std::vector<uint8_t> ToneMapSrgb8(const ImageF& image, float exposureStops = 0.0f);

// Clamp to [0, 1] (NaN gives 0), round to the nearest of 0..255, no transfer curve: the value
// taken as a display value, as the SPD reference images show NFF colours.
uint8_t LinearToDisplay8(float value);
// As ToneMapSrgb8 with LinearToDisplay8 in place of LinearToSrgb8.
std::vector<uint8_t> ToneMapDisplay8(const ImageF& image, float exposureStops = 0.0f);

enum class ColorMap { Viridis, Inferno };

// The colour of u in [0, 1] (clamped; NaN gives the colour of 0), linear interpolation in sRGB
// between 11 control points of matplotlib's perceptually uniform maps.
std::array<uint8_t, 3> MapColor(float u, ColorMap map = ColorMap::Inferno);

struct HeatMapOptions {
    ColorMap map = ColorMap::Inferno;
    // log scale: u = log1p(v - lo) / log1p(hi - lo), for counts that span decades.
    bool logScale = false;
    // The range mapped to [0, 1]; when lo >= hi the range is the finite min and max of the data.
    float lo = 0.0f;
    float hi = 0.0f;
};
// Values (row-major, one per pixel) to interleaved RGB bytes (values.size()*3). Non-finite
// values get the colour of lo.
std::vector<uint8_t> HeatMapRgb8(const std::vector<float>& values,
                                 const HeatMapOptions& options = {});

}  // namespace setmpi
