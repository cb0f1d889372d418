// A small streaming JSON writer for the --stats file and the benchmarks' one-line results.
// No DOM: keys and values are appended in call order, which is the order they appear in.
#pragma once

#include <concepts>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace setmpi {

// Builds one JSON text. Misuse (a value where a key is due, unbalanced End*, a second top-level
// value) throws std::logic_error: it is a programming error, never the user's.
//
//   JsonWriter w;
//   w.BeginObject().Field("scene", "balls.nff").Key("rays").BeginObject()
//    .Field("primary", uint64_t{263169}).EndObject().EndObject();
//   WriteJsonFile("stats.json", w.Str());
class JsonWriter {
public:
    // pretty: one member per line, `indent` spaces per level, "key": value; otherwise no
    // whitespace at all.
    explicit JsonWriter(bool pretty = true, int indent = 2);

    JsonWriter& BeginObject();
    JsonWriter& EndObject();
    JsonWriter& BeginArray();
    JsonWriter& EndArray();
    JsonWriter& Key(std::string_view key);

    // Strings: quotes, backslash and control characters escaped; valid UTF-8 passes through,
    // each byte of an invalid sequence becomes U+FFFD so the output is always valid JSON.
    JsonWriter& Value(std::string_view s);
    JsonWriter& Value(const std::string& s) { return Value(std::string_view(s)); }
    JsonWriter& Value(const char* s) { return Value(std::string_view(s)); }
    JsonWriter& Value(bool b);
    JsonWriter& Value(int64_t v);
    JsonWriter& Value(uint64_t v);
    // Every integer type other than bool, without ambiguity between int64 and uint64.
    template <std::integral T>
        requires(!std::same_as<T, bool>)
    JsonWriter& Value(T v) {
        if constexpr (std::is_signed_v<T>)
            return Value(static_cast<int64_t>(v));
        else
            return Value(static_cast<uint64_t>(v));
    }
    // Shortest text that reads back to the same number ("0.1", "1e+20"), always with a '.' or
    // an exponent so a reader sees a real; NaN and +-inf are written as 0.0 (interface.md: "A
    // zero denominator gives 0"; JSON has no NaN).
    JsonWriter& Value(double v);
    // As double, but the shortest text for the float (0.1f writes "0.1").
    JsonWriter& Value(float v);
    JsonWriter& Null();

    // Key(key).Value(v).
    template <typename T>
    JsonWriter& Field(std::string_view key, const T& v) {
        Key(key);
        return Value(v);
    }

    // True once the one top-level value is closed.
    bool Complete() const { return complete_; }
    // The text so far; pretty output ends with a newline once complete.
    const std::string& Str() const { return out_; }

private:
    struct Frame {
        bool isObject;
        int count;
        bool keyPending;  // objects: a key was written, its value is due
    };
    void BeforeValue();
    void AfterValue();
    void Newline();
    JsonWriter& Close(bool isObject);

    std::string out_;
    std::vector<Frame> stack_;
    bool pretty_;
    int indent_;
    bool complete_ = false;
};

// `s` as a JSON string literal, quotes included.
std::string JsonQuote(std::string_view s);
// A double as JsonWriter writes it.
std::string JsonNumber(double v);
std::string JsonNumber(float v);

// Writes `text` through an AtomicFile; throws RuntimeFailure "path: ..." on an I/O error.
void WriteJsonFile(const std::string& path, const std::string& text);

}  // namespace setmpi
