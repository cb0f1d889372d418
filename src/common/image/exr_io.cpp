#include "common/image/exr_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <Imath/half.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <fstream>
#include <set>

#include "common/util/atomic_file.h"
#include "common/util/errors.h"

namespace setmpi {

namespace {

Imf::PixelType ToImf(ExrPixelType t) {
    return t == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT;
}

void CheckImage(const std::string& path, const ImageF& image,
                const std::vector<ExrPixelType>& channelTypes) {
    if (image.width <= 0 || image.height <= 0)
        throw RuntimeFailure(path + ": cannot write an OpenEXR image of " +
                             std::to_string(image.width) + "x" + std::to_string(image.height) +
                             " pixels");
    if (image.channelNames.empty())
        throw RuntimeFailure(path + ": cannot write an OpenEXR image without channels");
    if (!image.Consistent())
        throw RuntimeFailure(path + ": image data holds " + std::to_string(image.data.size()) +
                             " values, expected " +
                             std::to_string(image.NumPixels() * image.channelNames.size()));
    if (channelTypes.size() != image.channelNames.size())
        throw RuntimeFailure(path + ": " + std::to_string(channelTypes.size()) +
                             " pixel types given for " +
                             std::to_string(image.channelNames.size()) + " channels");
    std::set<std::string> seen;
    for (const std::string& name : image.channelNames) {
        if (name.empty()) throw RuntimeFailure(path + ": empty OpenEXR channel name");
        if (!seen.insert(name).second)
            throw RuntimeFailure(path + ": duplicate OpenEXR channel name '" + name + "'");
    }
}

}  // namespace

void WriteExr(const std::string& path, const ImageF& image, ExrPixelType type,
              const ExrAttributes& attributes) {
    WriteExr(path, image, std::vector<ExrPixelType>(image.channelNames.size(), type), attributes);
}

void WriteExr(const std::string& path, const ImageF& image,
              const std::vector<ExrPixelType>& channelTypes, const ExrAttributes& attributes,
              int threads, ExrCompression compression) {
    CheckImage(path, image, channelTypes);
    AtomicFile file(path);
    try {
        Imf::Header header(image.width, image.height);
        // PIZ by default: on rendered float images both faster than ZIP and smaller (the
        // wavelet suits noisy floats; ZIP's deflate spends its time on bytes that do not
        // compress).
        header.compression() = compression == ExrCompression::kNone  ? Imf::NO_COMPRESSION
                               : compression == ExrCompression::kZip ? Imf::ZIP_COMPRESSION
                                                                     : Imf::PIZ_COMPRESSION;
        for (const auto& [name, value] : attributes)
            header.insert(name, Imf::StringAttribute(value));

        // OutputFile does not convert pixel types (InputFile does): HALF channels get a planar
        // half copy, FLOAT channels are read in place from the interleaved image.
        const std::size_t nChannels = image.channelNames.size();
        const std::size_t xStride = nChannels * sizeof(float);
        const std::size_t yStride = xStride * static_cast<std::size_t>(image.width);
        std::vector<std::vector<half>> halves;
        halves.reserve(nChannels);
        Imf::FrameBuffer frameBuffer;
        for (std::size_t c = 0; c < nChannels; ++c) {
            const std::string& name = image.channelNames[c];
            header.channels().insert(name, Imf::Channel(ToImf(channelTypes[c])));
            if (channelTypes[c] == ExrPixelType::Half) {
                std::vector<half>& h = halves.emplace_back(image.NumPixels());
                for (std::size_t i = 0; i < h.size(); ++i)
                    h[i] = half(image.data[i * nChannels + c]);
                frameBuffer.insert(name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(h.data()),
                                                    sizeof(half), sizeof(half) * image.width));
            } else {
                // OpenEXR's Slice takes char* though it only reads from it when writing.
                char* base =
                    const_cast<char*>(reinterpret_cast<const char*>(image.data.data() + c));
                frameBuffer.insert(name, Imf::Slice(Imf::FLOAT, base, xStride, yStride));
            }
        }

        // Our own stream, so that an error at close (disk full) is seen: OutputFile's
        // destructor swallows errors when it writes the offset table.
        std::ofstream os(file.TempPath(), std::ios::binary | std::ios::trunc);
        if (!os)
            throw std::runtime_error("cannot open '" + file.TempPath() +
                                     "' for writing: " + std::strerror(errno));
        {
            Imf::StdOFStream stream(os, file.TempPath().c_str());
            // OpenEXR compresses blocks of scanlines on its global pool: at least `threads`.
            if (threads > 1 && Imf::globalThreadCount() < threads) Imf::setGlobalThreadCount(threads);
            Imf::OutputFile out(stream, header, std::max(1, threads));
            out.setFrameBuffer(frameBuffer);
            out.writePixels(image.height);
        }
        os.close();
        if (os.fail()) throw std::runtime_error("error while closing '" + file.TempPath() + "'");
    } catch (const std::exception& e) {
        throw RuntimeFailure(path + ": cannot write OpenEXR: " + e.what());
    }
    file.Commit();
}

ExrImage ReadExr(const std::string& path) {
    try {
        Imf::InputFile in(path.c_str());
        const Imf::Header& header = in.header();
        const Imath::Box2i dw = header.dataWindow();
        ExrImage result;
        std::vector<std::string> names;
        for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
            names.push_back(it.name());
            result.channelTypes.push_back(it.channel().type == Imf::HALF ? ExrPixelType::Half
                                                                         : ExrPixelType::Float);
        }
        const int width = dw.max.x - dw.min.x + 1;
        const int height = dw.max.y - dw.min.y + 1;
        result.image = ImageF(width, height, names);

        const std::size_t xStride = names.size() * sizeof(float);
        const std::size_t yStride = xStride * static_cast<std::size_t>(width);
        Imf::FrameBuffer frameBuffer;
        for (std::size_t c = 0; c < names.size(); ++c) {
            char* base = reinterpret_cast<char*>(result.image.data.data() + c);
            frameBuffer.insert(names[c], Imf::Slice::Make(Imf::FLOAT, base, dw, xStride, yStride));
        }
        in.setFrameBuffer(frameBuffer);
        in.readPixels(dw.min.y, dw.max.y);

        for (auto it = header.begin(); it != header.end(); ++it) {
            if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
                result.attributes.emplace_back(it.name(), s->value());
        }
        return result;
    } catch (const RuntimeFailure&) {
        throw;
    } catch (const std::exception& e) {
        throw RuntimeFailure(path + ": cannot read OpenEXR: " + e.what());
    }
}

}  // namespace setmpi
