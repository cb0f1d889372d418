// Tests of src/common/util/json_writer.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "common/util/errors.h"
#include "common/util/json_writer.h"

namespace fs = std::filesystem;

namespace setmpi {
namespace {

TEST(JsonWriter, EscapesStrings) {
    EXPECT_EQ(JsonQuote("plain"), "\"plain\"");
    EXPECT_EQ(JsonQuote("a\"b\\c"), "\"a\\\"b\\\\c\"");
    EXPECT_EQ(JsonQuote("\n\r\t\b\f"), "\"\\n\\r\\t\\b\\f\"");
    EXPECT_EQ(JsonQuote(std::string("\x01\x1f", 2)), "\"\\u0001\\u001f\"");
    EXPECT_EQ(JsonQuote(std::string("a\0b", 3)), "\"a\\u0000b\"");
    EXPECT_EQ(JsonQuote("/ and \x7f"), "\"/ and \x7f\"");
    // Valid UTF-8 passes through untouched.
    EXPECT_EQ(JsonQuote("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82"),
              "\"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82\"");
    // Invalid bytes (a lone continuation, a truncated sequence, an overlong '/', a surrogate)
    // become U+FFFD so the text stays valid JSON.
    EXPECT_EQ(JsonQuote("\x80"), "\"\\ufffd\"");
    EXPECT_EQ(JsonQuote("x\xc3"), "\"x\\ufffd\"");
    EXPECT_EQ(JsonQuote("\xc0\xaf"), "\"\\ufffd\\ufffd\"");
    EXPECT_EQ(JsonQuote("\xed\xa0\x80"), "\"\\ufffd\\ufffd\\ufffd\"");
}

TEST(JsonWriter, Numbers) {
    EXPECT_EQ(JsonNumber(0.1), "0.1");
    EXPECT_EQ(JsonNumber(5.0), "5.0");
    EXPECT_EQ(JsonNumber(-2.5), "-2.5");
    EXPECT_EQ(JsonNumber(1e300), "1e+300");
    EXPECT_EQ(JsonNumber(0.1f), "0.1");
    EXPECT_EQ(JsonNumber(-0.0), "0.0");
    // No NaN or infinity in JSON: they are written as 0 (interface.md).
    EXPECT_EQ(JsonNumber(std::nan("")), "0.0");
    EXPECT_EQ(JsonNumber(std::numeric_limits<double>::infinity()), "0.0");
    EXPECT_EQ(JsonNumber(-std::numeric_limits<double>::infinity()), "0.0");
    EXPECT_EQ(JsonNumber(std::nanf("")), "0.0");
    // Shortest round trip.
    const double third = 1.0 / 3.0;
    EXPECT_EQ(std::stod(JsonNumber(third)), third);
    EXPECT_EQ(JsonNumber(third), "0.3333333333333333");

    JsonWriter w(false);
    w.BeginArray()
        .Value(std::numeric_limits<uint64_t>::max())
        .Value(std::numeric_limits<int64_t>::min())
        .Value(-7)
        .Value(7u)
        .Value(static_cast<short>(3))
        .Value(std::nan(""))
        .Value(true)
        .Value(false)
        .Null()
        .EndArray();
    EXPECT_EQ(w.Str(),
              "[18446744073709551615,-9223372036854775808,-7,7,3,0.0,true,false,null]");
}

TEST(JsonWriter, CompactNested) {
    JsonWriter w(false);
    w.BeginObject()
        .Field("scene", "balls.nff")
        .Field("ranks", 8)
        .Key("rays")
        .BeginObject()
        .Field("primary", uint64_t{263169})
        .EndObject()
        .Key("empty_obj")
        .BeginObject()
        .EndObject()
        .Key("empty_arr")
        .BeginArray()
        .EndArray()
        .Key("per_rank")
        .BeginArray()
        .BeginObject()
        .Field("rank", 0)
        .Field("role", std::string("host"))
        .Field("busy_s", 0.5)
        .EndObject()
        .EndArray()
        .EndObject();
    EXPECT_TRUE(w.Complete());
    EXPECT_EQ(w.Str(),
              "{\"scene\":\"balls.nff\",\"ranks\":8,\"rays\":{\"primary\":263169},"
              "\"empty_obj\":{},\"empty_arr\":[],\"per_rank\":[{\"rank\":0,\"role\":\"host\","
              "\"busy_s\":0.5}]}");
}

TEST(JsonWriter, Pretty) {
    JsonWriter w;
    w.BeginObject()
        .Field("a", 1)
        .Key("b")
        .BeginArray()
        .Value(1.5)
        .Value("x")
        .EndArray()
        .Key("c")
        .BeginObject()
        .EndObject()
        .EndObject();
    EXPECT_EQ(w.Str(),
              "{\n"
              "  \"a\": 1,\n"
              "  \"b\": [\n"
              "    1.5,\n"
              "    \"x\"\n"
              "  ],\n"
              "  \"c\": {}\n"
              "}\n");
}

TEST(JsonWriter, MisuseThrowsLogicError) {
    {
        JsonWriter w;
        w.BeginObject();
        EXPECT_THROW(w.Value(1), std::logic_error);  // value without a key
    }
    {
        JsonWriter w;
        w.BeginArray();
        EXPECT_THROW(w.Key("k"), std::logic_error);
        EXPECT_THROW(w.EndObject(), std::logic_error);
    }
    {
        JsonWriter w;
        w.Value(1);
        EXPECT_TRUE(w.Complete());
        EXPECT_THROW(w.Value(2), std::logic_error);
    }
    {
        JsonWriter w;
        w.BeginObject().Key("k");
        EXPECT_THROW(w.Key("k2"), std::logic_error);
        EXPECT_THROW(w.EndObject(), std::logic_error);
    }
}

class JsonFileTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("set_mpi_test_" + std::to_string(::getpid()) + "_json_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

TEST_F(JsonFileTest, WritesThroughAtomicFile) {
    const std::string path = (dir_ / "stats.json").string();
    WriteJsonFile(path, "{\"schema\":1}\n");
    std::ifstream is(path);
    std::string text((std::istreambuf_iterator<char>(is)), {});
    EXPECT_EQ(text, "{\"schema\":1}\n");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(JsonFileTest, FailedWriteThrowsAndLeavesNothing) {
    EXPECT_THROW(WriteJsonFile((dir_ / "missing" / "stats.json").string(), "{}"), RuntimeFailure);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 0);
}

}  // namespace
}  // namespace setmpi
