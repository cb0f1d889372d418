// Tests of src/common/image/image.cpp, image/exr_io.cpp, image/png_io.cpp and util/atomic_file.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "common/util/atomic_file.h"
#include "common/util/errors.h"
#include "support/temp_dir_test.h"
#include "common/image/exr_io.h"
#include "common/image/image.h"
#include "common/image/png_io.h"

namespace fs = std::filesystem;

namespace setmpi {
namespace {

using ImageIoTest = TempDirTest;

using AtomicFileTest = ImageIoTest;
using ExrTest = ImageIoTest;
using PngTest = ImageIoTest;

void WriteText(const std::string& path, const std::string& text) {
    std::ofstream os(path, std::ios::binary);
    os << text;
}

std::string ReadText(const std::string& path) {
    std::ifstream is(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(is), {});
}

TEST(ExrImageF, InterleavedLayoutAndHelpers) {
    ImageF img(3, 2, {"R", "G", "B", "Z"}, 0.5f);
    EXPECT_EQ(img.NumChannels(), 4);
    EXPECT_EQ(img.data.size(), 24u);
    EXPECT_TRUE(img.Consistent());
    img.Set(2, 1, 3, 7.0f);
    EXPECT_EQ(img.data[(1 * 3 + 2) * 4 + 3], 7.0f);
    EXPECT_EQ(img.Get(2, 1, 3), 7.0f);
    EXPECT_EQ(img.Pixel(2, 1)[3], 7.0f);
    EXPECT_EQ(img.ChannelIndex("Z"), 3);
    EXPECT_EQ(img.ChannelIndex("A"), -1);
    auto z = img.Channel(3);
    ASSERT_EQ(z.size(), 6u);
    EXPECT_EQ(z[5], 7.0f);
    EXPECT_EQ(z[0], 0.5f);
}

TEST_F(AtomicFileTest, CommitMovesTempOverFinal) {
    const std::string final = Path("out.txt");
    WriteText(final, "old");
    {
        AtomicFile f(final);
        EXPECT_NE(f.TempPath(), final);
        EXPECT_EQ(fs::path(f.TempPath()).parent_path(), fs::path(final).parent_path());
        WriteText(f.TempPath(), "new");
        EXPECT_EQ(ReadText(final), "old");  // untouched until Commit
        f.Commit();
        EXPECT_TRUE(f.Committed());
        EXPECT_FALSE(fs::exists(f.TempPath()));
    }
    EXPECT_EQ(ReadText(final), "new");
    EXPECT_EQ(FilesInDir(), 1);
}

TEST_F(AtomicFileTest, UncommittedLeavesNoFile) {
    const std::string final = Path("out.txt");
    std::string temp;
    {
        AtomicFile f(final);
        temp = f.TempPath();
        WriteText(temp, "half a file");
        ASSERT_TRUE(fs::exists(temp));
    }
    EXPECT_FALSE(fs::exists(temp));
    EXPECT_FALSE(fs::exists(final));
    EXPECT_EQ(FilesInDir(), 0);
}

TEST_F(AtomicFileTest, TwoAtOnceGetDistinctTempNames) {
    AtomicFile a(Path("x")), b(Path("x"));
    EXPECT_NE(a.TempPath(), b.TempPath());
}

TEST_F(AtomicFileTest, RemovePendingTempFilesUnlinksInProgressOnly) {
    const std::string done = Path("done.txt");
    {
        AtomicFile f(done);
        WriteText(f.TempPath(), "kept");
        f.Commit();
    }
    AtomicFile pending(Path("pending.txt"));
    WriteText(pending.TempPath(), "in progress");
    ASSERT_TRUE(fs::exists(pending.TempPath()));
    RemovePendingTempFiles();
    EXPECT_FALSE(fs::exists(pending.TempPath()));
    EXPECT_EQ(ReadText(done), "kept");
    pending.Abandon();
    EXPECT_EQ(FilesInDir(), 1);
}

TEST_F(AtomicFileTest, RegistryHoldsAbsolutePaths) {
    // A relative final path must still be found by RemovePendingTempFiles after a chdir.
    const fs::path old = fs::current_path();
    fs::current_path(dir_);
    AtomicFile pending("relative.txt");
    WriteText(pending.TempPath(), "x");
    fs::current_path(old);
    RemovePendingTempFiles();
    EXPECT_EQ(FilesInDir(), 0);
}

TEST_F(AtomicFileTest, FailedRenameThrowsAndRemovesTemp) {
    const std::string final = Path("is_a_dir");
    fs::create_directories(fs::path(final) / "child");
    AtomicFile f(final);
    WriteText(f.TempPath(), "data");
    EXPECT_THROW(f.Commit(), RuntimeFailure);
    EXPECT_FALSE(fs::exists(f.TempPath()));
    EXPECT_EQ(FilesInDir(), 1);  // only the directory
}

ImageF TestImage(int w, int h, std::vector<std::string> channels) {
    ImageF img(w, h, std::move(channels));
    for (std::size_t i = 0; i < img.data.size(); ++i)
        img.data[i] = 0.25f * static_cast<float>(i % 17) - 1.0f + 1e-3f * static_cast<float>(i);
    return img;
}

TEST_F(ExrTest, FloatRoundTripIsExactWithAttributes) {
    ImageF img = TestImage(7, 5, {"R", "G", "B", "Z", "cost.tests"});
    img.Set(1, 1, 3, std::numeric_limits<float>::infinity());
    img.Set(2, 1, 3, 1.0e-30f);
    const ExrAttributes attrs = {{"set.scene", "balls.nff"},
                                 {"set.options", "--accel set --cells 8x8"},
                                 {"set.rays", "263169"}};
    const std::string path = Path("img.exr");
    WriteExr(path, img, ExrPixelType::Float, attrs);
    EXPECT_EQ(FilesInDir(), 1);

    const ExrImage back = ReadExr(path);
    ASSERT_EQ(back.image.width, 7);
    ASSERT_EQ(back.image.height, 5);
    ASSERT_EQ(back.image.NumChannels(), 5);
    for (ExrPixelType t : back.channelTypes) EXPECT_EQ(t, ExrPixelType::Float);
    for (int c = 0; c < img.NumChannels(); ++c) {
        const int bc = back.image.ChannelIndex(img.channelNames[c]);
        ASSERT_GE(bc, 0) << img.channelNames[c];
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x)
                EXPECT_EQ(back.image.Get(x, y, bc), img.Get(x, y, c))
                    << img.channelNames[c] << " at " << x << "," << y;
    }
    for (const auto& [name, value] : attrs) {
        bool found = false;
        for (const auto& [n, v] : back.attributes)
            if (n == name) {
                found = true;
                EXPECT_EQ(v, value);
            }
        EXPECT_TRUE(found) << name;
    }
}

TEST_F(ExrTest, EveryCompressionIsLosslessAndTheChosenOne) {
    // Flat patches (as a render's background and walls) with a few specials: every compression
    // reads back bit for bit; "none" stores at least the raw floats, PIZ and ZIP far less (so
    // the choice reached the file).
    const int w = 64, h = 48;
    ImageF img(w, h, {"R", "G", "B"});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) img.Set(x, y, c, 0.25f * float((x / 8 + y / 8) % 4) + 0.1f * float(c));
    img.Set(3, 4, 0, std::numeric_limits<float>::infinity());
    img.Set(5, 6, 1, 1.0e-40f);  // denormal
    const size_t raw = size_t(w) * size_t(h) * 3 * sizeof(float);
    for (ExrCompression c : {ExrCompression::kPiz, ExrCompression::kZip, ExrCompression::kNone}) {
        const std::string path = Path("c" + std::to_string(int(c)) + ".exr");
        WriteExr(path, img, std::vector<ExrPixelType>(3, ExrPixelType::Float), {}, 2, c);
        const ExrImage back = ReadExr(path);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (const char* name : {"R", "G", "B"}) {
                    const int i = img.ChannelIndex(name), j = back.image.ChannelIndex(name);
                    EXPECT_EQ(std::bit_cast<uint32_t>(back.image.Get(x, y, j)),
                              std::bit_cast<uint32_t>(img.Get(x, y, i)))
                        << int(c) << " " << name << " at " << x << "," << y;
                }
        const size_t bytes = fs::file_size(path);
        if (c == ExrCompression::kNone) EXPECT_GE(bytes, raw);
        else EXPECT_LT(bytes, raw / 2) << int(c);
    }
}

TEST_F(ExrTest, HalfRoundTripRoundsToHalf) {
    ImageF img(4, 3, {"Y"});
    const float exact[] = {0.0f, 0.5f, -2.0f, 1024.0f, 0.25f, 65504.0f};
    for (std::size_t i = 0; i < img.data.size(); ++i)
        img.data[i] = i < 6 ? exact[i] : 0.1f * static_cast<float>(i);
    const std::string path = Path("half.exr");
    WriteExr(path, img, ExrPixelType::Half, {{"note", "half"}});
    const ExrImage back = ReadExr(path);
    ASSERT_EQ(back.channelTypes.size(), 1u);
    EXPECT_EQ(back.channelTypes[0], ExrPixelType::Half);
    ASSERT_EQ(back.image.data.size(), img.data.size());
    for (std::size_t i = 0; i < img.data.size(); ++i) {
        if (i < 6)
            EXPECT_EQ(back.image.data[i], img.data[i]) << i;
        else
            EXPECT_NEAR(back.image.data[i], img.data[i], img.data[i] * (1.0f / 1024.0f)) << i;
    }
}

TEST_F(ExrTest, PerChannelPixelTypes) {
    ImageF img = TestImage(3, 3, {"R", "G", "B", "Z"});
    const std::string path = Path("mixed.exr");
    WriteExr(path, img,
             {ExrPixelType::Half, ExrPixelType::Half, ExrPixelType::Half, ExrPixelType::Float},
             {});
    const ExrImage back = ReadExr(path);
    for (int c = 0; c < back.image.NumChannels(); ++c)
        EXPECT_EQ(back.channelTypes[c], back.image.channelNames[c] == "Z" ? ExrPixelType::Float
                                                                          : ExrPixelType::Half);
    const int z = back.image.ChannelIndex("Z");
    EXPECT_EQ(back.image.Get(2, 2, z), img.Get(2, 2, 3));
}

TEST_F(ExrTest, WriteToMissingDirectoryThrowsAndLeavesNothing) {
    const std::string path = Path("missing/img.exr");
    try {
        WriteExr(path, TestImage(2, 2, {"R", "G", "B"}));
        FAIL() << "no exception";
    } catch (const RuntimeFailure& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_EQ(FilesInDir(), 0);
}

TEST_F(ExrTest, BadImagesAreRejected) {
    ImageF dup = TestImage(2, 2, {"R", "R"});
    EXPECT_THROW(WriteExr(Path("dup.exr"), dup), RuntimeFailure);
    ImageF bad = TestImage(2, 2, {"R"});
    bad.data.pop_back();
    EXPECT_THROW(WriteExr(Path("bad.exr"), bad), RuntimeFailure);
    EXPECT_THROW(WriteExr(Path("empty.exr"), ImageF(0, 0, {"R"})), RuntimeFailure);
    EXPECT_EQ(FilesInDir(), 0);
}

TEST_F(ExrTest, ReadRejectsNonExr) {
    WriteText(Path("junk.exr"), "this is not an OpenEXR file");
    try {
        ReadExr(Path("junk.exr"));
        FAIL() << "no exception";
    } catch (const RuntimeFailure& e) {
        EXPECT_NE(std::string(e.what()).find("junk.exr"), std::string::npos) << e.what();
    }
    EXPECT_THROW(ReadExr(Path("absent.exr")), RuntimeFailure);
}

TEST_F(PngTest, RgbRoundTrip) {
    const int w = 5, h = 3;
    std::vector<uint8_t> rgb(w * h * 3);
    for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 37 + 11);
    const std::string path = Path("img.png");
    WritePngRgb(path, w, h, rgb);
    EXPECT_EQ(FilesInDir(), 1);
    const PngImage back = ReadPng(path);
    EXPECT_EQ(back.width, w);
    EXPECT_EQ(back.height, h);
    EXPECT_EQ(back.channels, 3);
    EXPECT_EQ(back.data, rgb);
}

TEST_F(PngTest, GreyRoundTrip) {
    const int w = 4, h = 6;
    std::vector<uint8_t> grey(w * h);
    for (std::size_t i = 0; i < grey.size(); ++i) grey[i] = static_cast<uint8_t>(i * 11);
    const std::string path = Path("grey.png");
    WritePngGrey(path, w, h, grey);
    const PngImage back = ReadPng(path);
    EXPECT_EQ(back.channels, 1);
    EXPECT_EQ(back.data, grey);
}

TEST_F(PngTest, FailedWritesThrowAndLeaveNothing) {
    std::vector<uint8_t> rgb(2 * 2 * 3, 100);
    EXPECT_THROW(WritePngRgb(Path("missing/x.png"), 2, 2, rgb), RuntimeFailure);
    EXPECT_THROW(WritePngRgb(Path("short.png"), 3, 2, rgb), RuntimeFailure);
    EXPECT_EQ(FilesInDir(), 0);
    WriteText(Path("junk.png"), "not a png");
    EXPECT_THROW(ReadPng(Path("junk.png")), RuntimeFailure);
}

TEST(PngToneMap, SrgbTransfer) {
    EXPECT_EQ(LinearToSrgb8(0.0f), 0);
    EXPECT_EQ(LinearToSrgb8(1.0f), 255);
    EXPECT_EQ(LinearToSrgb8(-3.0f), 0);
    EXPECT_EQ(LinearToSrgb8(7.0f), 255);
    EXPECT_EQ(LinearToSrgb8(std::nanf("")), 0);
    EXPECT_EQ(LinearToSrgb8(0.5f), 188);           // 0.7354 * 255
    EXPECT_EQ(LinearToSrgb8(0.18f), 118);          // middle grey
    EXPECT_NEAR(LinearToSrgb(0.002f), 0.02584f, 1e-6f);  // linear toe
    // Monotone over the whole range.
    int prev = 0;
    for (int i = 0; i <= 1000; ++i) {
        int v = LinearToSrgb8(i / 1000.0f);
        EXPECT_GE(v, prev);
        prev = v;
    }
}

TEST(PngToneMap, ImageToRgbWithExposure) {
    ImageF img(2, 1, {"B", "G", "R"});  // EXR order: names, not positions, pick the channels
    img.Set(0, 0, 2, 1.0f);              // R
    img.Set(1, 0, 0, 0.25f);             // B
    auto rgb = ToneMapSrgb8(img);
    ASSERT_EQ(rgb.size(), 6u);
    EXPECT_EQ(rgb[0], 255);
    EXPECT_EQ(rgb[1], 0);
    EXPECT_EQ(rgb[2], 0);
    EXPECT_EQ(rgb[5], LinearToSrgb8(0.25f));
    auto brighter = ToneMapSrgb8(img, 1.0f);
    EXPECT_EQ(brighter[5], LinearToSrgb8(0.5f));

    ImageF grey(1, 1, {"Z"}, 0.5f);
    auto g = ToneMapSrgb8(grey);
    EXPECT_EQ(g[0], 188);
    EXPECT_EQ(g[1], 188);
    EXPECT_EQ(g[2], 188);
}

// The NFF colour 0.5 is the display value 128 (as the SPD reference images show it), while
// sRGB-encoding the same linear value gives 188: the paler preview of before.
TEST(PngToneMap, DisplayKeepsTheValueSrgbEncodesIt) {
    ImageF img(2, 1, {"R", "G", "B"});
    for (int c = 0; c < 3; ++c) img.Set(0, 0, c, 0.5f);
    img.Set(1, 0, 0, 0.2f);
    img.Set(1, 0, 1, 2.0f);  // clamped
    img.Set(1, 0, 2, std::nanf(""));
    const auto display = ToneMapDisplay8(img);
    const auto srgb = ToneMapSrgb8(img);
    ASSERT_EQ(display.size(), 6u);
    EXPECT_EQ(display[0], 128);
    EXPECT_EQ(srgb[0], 188);
    EXPECT_EQ(display[3], 51);
    EXPECT_EQ(srgb[3], LinearToSrgb8(0.2f));
    EXPECT_EQ(display[4], 255);
    EXPECT_EQ(display[5], 0);
    EXPECT_EQ(ToneMapDisplay8(img, 1.0f)[3], 102);
}

TEST(PngHeatMap, EndpointsAndScale) {
    EXPECT_EQ(MapColor(0.0f, ColorMap::Viridis), (std::array<uint8_t, 3>{0x44, 0x01, 0x54}));
    EXPECT_EQ(MapColor(1.0f, ColorMap::Viridis), (std::array<uint8_t, 3>{0xfd, 0xe7, 0x25}));
    EXPECT_EQ(MapColor(0.0f, ColorMap::Inferno), (std::array<uint8_t, 3>{0x00, 0x00, 0x04}));
    EXPECT_EQ(MapColor(2.0f, ColorMap::Inferno), (std::array<uint8_t, 3>{0xfc, 0xff, 0xa4}));
    EXPECT_EQ(MapColor(std::nanf("")), MapColor(0.0f));
    // Inferno gets brighter (sum of channels) from end to end.
    EXPECT_LT(MapColor(0.2f)[0] + MapColor(0.2f)[1] + MapColor(0.2f)[2],
              MapColor(0.8f)[0] + MapColor(0.8f)[1] + MapColor(0.8f)[2]);

    const std::vector<float> values = {0.0f, 5.0f, 10.0f, std::nanf("")};
    auto lin = HeatMapRgb8(values);  // auto range [0, 10]
    ASSERT_EQ(lin.size(), 12u);
    auto c0 = MapColor(0.0f), c5 = MapColor(0.5f), c10 = MapColor(1.0f);
    EXPECT_EQ(lin[0], c0[0]);
    EXPECT_EQ(lin[3], c5[0]);
    EXPECT_EQ(lin[6], c10[0]);
    EXPECT_EQ(lin[9], c0[0]);  // NaN gets the colour of lo

    HeatMapOptions logOpt;
    logOpt.logScale = true;
    logOpt.lo = 0.0f;
    logOpt.hi = 99.0f;
    auto lg = HeatMapRgb8({9.0f}, logOpt);  // log1p(9) / log1p(99) = 0.5
    auto c = MapColor(0.5f);
    EXPECT_EQ(lg[0], c[0]);
    EXPECT_EQ(lg[1], c[1]);
    EXPECT_EQ(lg[2], c[2]);

    auto flat = HeatMapRgb8({3.0f, 3.0f});  // no range: everything is lo
    EXPECT_EQ(flat[0], c0[0]);
}

}  // namespace
}  // namespace setmpi
