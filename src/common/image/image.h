// A multi-channel float image: the in-memory form of every picture we write (shaded RGB, depth,
// cost channels) and of the EXR files we read back in tests.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace setmpi {

// Interleaved storage, row 0 at the top, column 0 at the left:
//   data[(y * width + x) * NumChannels() + c]
// so one pixel's channels are adjacent (what a renderer writes one pixel at a time).
struct ImageF {
    int width = 0;
    int height = 0;
    std::vector<std::string> channelNames;
    std::vector<float> data;

    ImageF() = default;
    ImageF(int width, int height, std::vector<std::string> channelNames, float fill = 0.0f);

    int NumChannels() const { return static_cast<int>(channelNames.size()); }
    std::size_t NumPixels() const {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
    // -1 when the image has no channel of that name.
    int ChannelIndex(std::string_view name) const;

    std::size_t Index(int x, int y, int c) const {
        return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(x)) *
                   channelNames.size() +
               static_cast<std::size_t>(c);
    }
    float Get(int x, int y, int c) const { return data[Index(x, y, c)]; }
    void Set(int x, int y, int c, float v) { data[Index(x, y, c)] = v; }
    float* Pixel(int x, int y) { return data.data() + Index(x, y, 0); }
    const float* Pixel(int x, int y) const { return data.data() + Index(x, y, 0); }

    // One channel as a planar row-major copy (width * height values).
    std::vector<float> Channel(int c) const;
    // True when data holds exactly width * height * NumChannels() values.
    bool Consistent() const;
};

}  // namespace setmpi
