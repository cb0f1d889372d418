#include "common/util/json_writer.h"

#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "common/util/atomic_file.h"
#include "common/util/errors.h"

namespace setmpi {

namespace {

// Length of the valid UTF-8 sequence starting at s[i], or 0 when it is not one (overlong
// forms, surrogates and code points past U+10FFFF are invalid too).
std::size_t Utf8Length(std::string_view s, std::size_t i) {
    const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char c = b(i);
    std::size_t n;
    uint32_t cp;
    if (c >= 0xc2 && c <= 0xdf) {
        n = 2;
        cp = c & 0x1f;
    } else if (c >= 0xe0 && c <= 0xef) {
        n = 3;
        cp = c & 0x0f;
    } else if (c >= 0xf0 && c <= 0xf4) {
        n = 4;
        cp = c & 0x07;
    } else {
        return 0;
    }
    if (i + n > s.size()) return 0;
    for (std::size_t k = 1; k < n; ++k) {
        if ((b(i + k) & 0xc0) != 0x80) return 0;
        cp = cp << 6 | (b(i + k) & 0x3f);
    }
    if ((n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000) || cp > 0x10ffff ||
        (cp >= 0xd800 && cp <= 0xdfff))
        return 0;
    return n;
}

template <typename F>
std::string ShortestReal(F v) {
    if (!std::isfinite(v) || v == 0) return "0.0";
    char buf[64];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, end);
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}

}  // namespace

std::string JsonQuote(std::string_view s) {
    static const char kHex[] = "0123456789abcdef";
    std::string out;
    out.reserve(s.size() + 2);
    out += '"';
    for (std::size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        if (c >= 0x80) {
            const std::size_t n = Utf8Length(s, i);
            if (n == 0) {
                out += "\\ufffd";
                ++i;
            } else {
                out.append(s.substr(i, n));
                i += n;
            }
            continue;
        }
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\b': out += "\\b"; break;
            case '\f': out += "\\f"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (c < 0x20) {
                    out += "\\u00";
                    out += kHex[c >> 4];
                    out += kHex[c & 0xf];
                } else {
                    out += static_cast<char>(c);
                }
        }
        ++i;
    }
    out += '"';
    return out;
}

std::string JsonNumber(double v) { return ShortestReal(v); }
std::string JsonNumber(float v) { return ShortestReal(v); }

JsonWriter::JsonWriter(bool pretty, int indent) : pretty_(pretty), indent_(indent) {}

void JsonWriter::Newline() {
    if (!pretty_) return;
    out_ += '\n';
    out_.append(stack_.size() * static_cast<std::size_t>(indent_), ' ');
}

void JsonWriter::BeforeValue() {
    if (complete_) throw std::logic_error("JsonWriter: a second top-level value");
    if (stack_.empty()) return;
    Frame& f = stack_.back();
    if (f.isObject) {
        if (!f.keyPending) throw std::logic_error("JsonWriter: a value in an object needs a key");
        f.keyPending = false;
        return;  // Key() already wrote the separator
    }
    if (f.count > 0) out_ += ',';
    Newline();
}

void JsonWriter::AfterValue() {
    if (stack_.empty()) {
        complete_ = true;
        if (pretty_) out_ += '\n';
    } else {
        ++stack_.back().count;
    }
}

JsonWriter& JsonWriter::Key(std::string_view key) {
    if (stack_.empty() || !stack_.back().isObject)
        throw std::logic_error("JsonWriter: a key outside an object");
    Frame& f = stack_.back();
    if (f.keyPending) throw std::logic_error("JsonWriter: two keys in a row");
    if (f.count > 0) out_ += ',';
    Newline();
    out_ += JsonQuote(key);
    out_ += pretty_ ? ": " : ":";
    f.keyPending = true;
    return *this;
}

JsonWriter& JsonWriter::BeginObject() {
    BeforeValue();
    out_ += '{';
    stack_.push_back({true, 0, false});
    return *this;
}

JsonWriter& JsonWriter::BeginArray() {
    BeforeValue();
    out_ += '[';
    stack_.push_back({false, 0, false});
    return *this;
}

JsonWriter& JsonWriter::Close(bool isObject) {
    if (stack_.empty() || stack_.back().isObject != isObject)
        throw std::logic_error(isObject ? "JsonWriter: EndObject without an open object"
                                        : "JsonWriter: EndArray without an open array");
    if (stack_.back().keyPending) throw std::logic_error("JsonWriter: a key without a value");
    const bool empty = stack_.back().count == 0;
    stack_.pop_back();
    if (!empty) Newline();
    out_ += isObject ? '}' : ']';
    AfterValue();
    return *this;
}

JsonWriter& JsonWriter::EndObject() { return Close(true); }
JsonWriter& JsonWriter::EndArray() { return Close(false); }

JsonWriter& JsonWriter::Value(std::string_view s) {
    BeforeValue();
    out_ += JsonQuote(s);
    AfterValue();
    return *this;
}

JsonWriter& JsonWriter::Value(bool b) {
    BeforeValue();
    out_ += b ? "true" : "false";
    AfterValue();
    return *this;
}

JsonWriter& JsonWriter::Value(int64_t v) {
    BeforeValue();
    out_ += std::to_string(v);
    AfterValue();
    return *this;
}

JsonWriter& JsonWriter::Value(uint64_t v) {
    BeforeValue();
    out_ += std::to_string(v);
    AfterValue();
    return *this;
}

JsonWriter& JsonWriter::Value(double v) {
    BeforeValue();
    out_ += ShortestReal(v);
    AfterValue();
    return *this;
}

JsonWriter& JsonWriter::Value(float v) {
    BeforeValue();
    out_ += ShortestReal(v);
    AfterValue();
    return *this;
}

JsonWriter& JsonWriter::Null() {
    BeforeValue();
    out_ += "null";
    AfterValue();
    return *this;
}

void WriteJsonFile(const std::string& path, const std::string& text) {
    AtomicFile file(path);
    std::ofstream os(file.TempPath(), std::ios::binary | std::ios::trunc);
    if (!os)
        throw RuntimeFailure(path + ": cannot open '" + file.TempPath() +
                             "' for writing: " + std::strerror(errno));
    os.write(text.data(), static_cast<std::streamsize>(text.size()));
    os.close();
    if (os.fail()) throw RuntimeFailure(path + ": cannot write JSON: " + std::strerror(errno));
    file.Commit();
}

}  // namespace setmpi
