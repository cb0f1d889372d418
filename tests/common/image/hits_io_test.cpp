// Tests of src/common/image/hits_io.cpp, and of scripts/check/diff-hits when python3 with numpy is there.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/util/errors.h"
#include "support/temp_dir_test.h"
#include "common/image/hits_io.h"

namespace fs = std::filesystem;

namespace setmpi {
namespace {

using HitsTest = TempDirTest;

using HitsScriptTest = HitsTest;

std::vector<uint8_t> ReadBytes(const std::string& path) {
    std::ifstream is(path, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(is), {});
}

void WriteBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
    std::ofstream os(path, std::ios::binary);
    os.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

// Little-endian decoding written independently of image/hits_io.cpp.
uint32_t Le32(const std::vector<uint8_t>& b, std::size_t at) {
    return b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (static_cast<uint32_t>(b[at + 3]) << 24);
}

HitMap SampleHits() {
    HitMap hits(5, 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x)
            if ((x + y) % 3 != 0) hits.Set(x, y, Hit{1.5f + 0.1f * x + y, 10 * y + x});
    return hits;
}

TEST_F(HitsTest, RoundTrip) {
    const HitMap hits = SampleHits();
    const std::string path = Path("hits.bin");
    WriteHits(path, hits);
    EXPECT_EQ(FilesInDir(), 1);
    const HitMap back = ReadHits(path);
    EXPECT_EQ(back.width, 5);
    EXPECT_EQ(back.height, 3);
    EXPECT_EQ(back.ids, hits.ids);
    ASSERT_EQ(back.t.size(), hits.t.size());
    for (std::size_t i = 0; i < hits.t.size(); ++i)
        EXPECT_EQ(std::memcmp(&back.t[i], &hits.t[i], 4), 0) << i;
    EXPECT_FALSE(back.Get(0, 0).Valid());
    EXPECT_EQ(back.Get(1, 0).primId, 1);
    EXPECT_EQ(back.Get(1, 0).t, 1.6f);
}

TEST_F(HitsTest, ByteLayoutMatchesInterface) {
    HitMap hits(3, 2);
    hits.Set(1, 0, Hit{2.0f, 7});  // second record of the top row
    hits.Set(0, 1, Hit{0.5f, 0x01020304});
    const std::string path = Path("hits.bin");
    WriteHits(path, hits);
    const std::vector<uint8_t> b = ReadBytes(path);
    ASSERT_EQ(b.size(), 16u + 6u * 8u);
    EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "HITS");
    EXPECT_EQ(Le32(b, 4), 1u);
    EXPECT_EQ(Le32(b, 8), 3u);
    EXPECT_EQ(Le32(b, 12), 2u);
    // Record 0 (0,0): a miss, id -1 and t +inf (0x7f800000).
    EXPECT_EQ(Le32(b, 16), 0xffffffffu);
    EXPECT_EQ(Le32(b, 20), 0x7f800000u);
    // Record 1 (1,0): id 7, t 2.0 (0x40000000).
    EXPECT_EQ(Le32(b, 24), 7u);
    EXPECT_EQ(Le32(b, 28), 0x40000000u);
    // Record 3 (0,1): row-major, the first ray of the second row.
    EXPECT_EQ(b[16 + 3 * 8 + 0], 0x04);
    EXPECT_EQ(b[16 + 3 * 8 + 3], 0x01);
    EXPECT_EQ(Le32(b, 16 + 3 * 8 + 4), 0x3f000000u);
}

TEST_F(HitsTest, SetStoresMissAsMinusOneAndInf) {
    HitMap hits(1, 1);
    hits.Set(0, 0, Hit{3.0f, -1});
    EXPECT_EQ(hits.ids[0], -1);
    EXPECT_TRUE(std::isinf(hits.t[0]));
}

void ExpectInputError(const std::string& path, const std::string& fragment) {
    try {
        ReadHits(path);
        ADD_FAILURE() << "no exception for " << path;
    } catch (const InputError& e) {
        EXPECT_EQ(e.File(), path);
        EXPECT_EQ(e.Line(), 0);
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
}

TEST_F(HitsTest, ReaderRejectsBadFiles) {
    const std::string good = Path("good.bin");
    WriteHits(good, SampleHits());
    const std::vector<uint8_t> bytes = ReadBytes(good);

    std::vector<uint8_t> truncated(bytes.begin(), bytes.end() - 3);
    WriteBytes(Path("truncated.bin"), truncated);
    ExpectInputError(Path("truncated.bin"), "expected");

    std::vector<uint8_t> trailing = bytes;
    trailing.push_back(0);
    WriteBytes(Path("trailing.bin"), trailing);
    ExpectInputError(Path("trailing.bin"), "expected");

    std::vector<uint8_t> magic = bytes;
    magic[0] = 'X';
    WriteBytes(Path("magic.bin"), magic);
    ExpectInputError(Path("magic.bin"), "HITS");

    std::vector<uint8_t> version = bytes;
    version[4] = 2;
    WriteBytes(Path("version.bin"), version);
    ExpectInputError(Path("version.bin"), "version 2");

    std::vector<uint8_t> negative = bytes;
    negative[11] = 0x80;  // width < 0
    WriteBytes(Path("negative.bin"), negative);
    ExpectInputError(Path("negative.bin"), "grid");

    // A forged header whose 16 + 8*w*h overflows 64 bits must not pass the size check.
    std::vector<uint8_t> huge = bytes;
    for (int i = 8; i < 16; ++i) huge[i] = 0xff;
    huge[11] = huge[15] = 0x7f;
    WriteBytes(Path("huge.bin"), huge);
    ExpectInputError(Path("huge.bin"), "expected");

    WriteBytes(Path("short.bin"), {'H', 'I', 'T'});
    ExpectInputError(Path("short.bin"), "header");

    ExpectInputError(Path("absent.bin"), "cannot open");
}

TEST_F(HitsTest, FailedWriteThrowsAndLeavesNothing) {
    EXPECT_THROW(WriteHits(Path("missing/hits.bin"), SampleHits()), RuntimeFailure);
    HitMap bad = SampleHits();
    bad.t.pop_back();
    EXPECT_THROW(WriteHits(Path("bad.bin"), bad), RuntimeFailure);
    EXPECT_THROW(WriteHits(Path("empty.bin"), HitMap()), RuntimeFailure);
    EXPECT_EQ(FilesInDir(), 0);
}

// scripts/check/diff-hits needs python3 with numpy (scripts/lib/requirements.txt); skipped without them.
int RunShell(const std::string& command) {
    const int status = std::system((command + " >/dev/null 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string DiffHits() { return std::string("python3 ") + SET_SOURCE_DIR + "/scripts/check/diff-hits"; }

TEST_F(HitsScriptTest, ExitCodes) {
    if (RunShell("python3 -c 'import numpy'") != 0) GTEST_SKIP() << "python3 with numpy not found";
    const HitMap a = SampleHits();
    WriteHits(Path("a.bin"), a);
    WriteHits(Path("a2.bin"), a);
    HitMap idDiff = a;
    idDiff.Set(2, 1, Hit{9.0f, 99});
    WriteHits(Path("id.bin"), idDiff);
    HitMap tDiff = a;
    tDiff.t[a.Index(1, 0)] *= 1.0f + 1e-6f;
    WriteHits(Path("t.bin"), tDiff);
    WriteHits(Path("other_size.bin"), HitMap(4, 4));
    std::ofstream(Path("junk.bin")) << "JUNKJUNKJUNKJUNK";

    EXPECT_EQ(RunShell(DiffHits() + " " + Path("a.bin") + " " + Path("a2.bin")), 0);
    EXPECT_EQ(RunShell(DiffHits() + " " + Path("a.bin") + " " + Path("id.bin")), 1);
    EXPECT_EQ(RunShell(DiffHits() + " " + Path("a.bin") + " " + Path("t.bin")), 1);
    EXPECT_EQ(
        RunShell(DiffHits() + " --tolerance-t 1e-5 " + Path("a.bin") + " " + Path("t.bin")), 0);
    EXPECT_EQ(RunShell(DiffHits() + " " + Path("a.bin") + " " + Path("other_size.bin")), 1);
    EXPECT_EQ(RunShell(DiffHits() + " " + Path("a.bin") + " " + Path("junk.bin")), 2);
    EXPECT_EQ(RunShell(DiffHits() + " " + Path("a.bin") + " " + Path("absent.bin")), 2);
    EXPECT_EQ(RunShell(DiffHits() + " --help"), 0);

    if (RunShell("python3 -c 'import PIL'") == 0) {
        EXPECT_EQ(RunShell(DiffHits() + " --png " + Path("d.png") + " " + Path("a.bin") + " " +
                      Path("id.bin")),
                  1);
        EXPECT_TRUE(fs::exists(Path("d.png")));
    }
}

}  // namespace
}  // namespace setmpi
