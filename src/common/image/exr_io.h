// OpenEXR output of the rendered image (linear RGB, depth, cost channels) with string header
// attributes that make the file explain itself (scene, options, ray counts).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "common/image/image.h"

namespace setmpi {

enum class ExrPixelType { Float, Half };

// Lossless compressions only (the pixels read back bit for bit). PIZ is the smallest on
// rendered floats; none writes ~1.6x larger files in a tenth of the time (for studies that
// compare and delete their images).
enum class ExrCompression { kPiz, kZip, kNone };

// Name/value pairs stored as Imf::StringAttribute in the header.
using ExrAttributes = std::vector<std::pair<std::string, std::string>>;

// Writes every channel of `image` with one pixel type (PIZ compression, lossless, data window
// at the origin) through an AtomicFile. Channel names are free ("R", "Z", "cost.tests") but
// must be non-empty and distinct. Throws RuntimeFailure "path: ..." with the library's message;
// nothing is left at `path` then.
void WriteExr(const std::string& path, const ImageF& image, ExrPixelType type = ExrPixelType::Float,
              const ExrAttributes& attributes = {});
// The same with one pixel type per channel (e.g. HALF colour beside FLOAT depth), compressed
// on `threads` threads (the same file whatever their number).
void WriteExr(const std::string& path, const ImageF& image,
              const std::vector<ExrPixelType>& channelTypes, const ExrAttributes& attributes,
              int threads = 1, ExrCompression compression = ExrCompression::kPiz);

// What ReadExr returns. OpenEXR keeps channels sorted by name, so channelNames come back in
// that order (R, G, B reads as B, G, R); attributes are every string attribute, sorted by name.
struct ExrImage {
    ImageF image;
    std::vector<ExrPixelType> channelTypes;  // parallel to image.channelNames
    ExrAttributes attributes;
};

// Reads a scan-line or tiled EXR, every channel as float (UINT channels are converted as the
// library does). Throws RuntimeFailure "path: ..." on any error.
ExrImage ReadExr(const std::string& path);

}  // namespace setmpi
