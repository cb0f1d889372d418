#include "common/image/image.h"

#include <utility>

namespace setmpi {

ImageF::ImageF(int width, int height, std::vector<std::string> channelNames, float fill)
    : width(width), height(height), channelNames(std::move(channelNames)) {
    data.assign(NumPixels() * this->channelNames.size(), fill);
}

int ImageF::ChannelIndex(std::string_view name) const {
    for (std::size_t i = 0; i < channelNames.size(); ++i)
        if (channelNames[i] == name) return static_cast<int>(i);
    return -1;
}

std::vector<float> ImageF::Channel(int c) const {
    std::vector<float> out(NumPixels());
    const std::size_t n = channelNames.size();
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = data[i * n + static_cast<std::size_t>(c)];
    return out;
}

bool ImageF::Consistent() const {
    return width >= 0 && height >= 0 && data.size() == NumPixels() * channelNames.size();
}

}  // namespace setmpi
