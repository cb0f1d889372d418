// Text helpers shared by the scene loaders (NFF parser, OBJ pre-scan, file reading): number
// parsing that rejects what std::from_chars lets through, UTF-8 validation, whole-file reads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace setmpi {

enum class NumberStatus : uint8_t {
    kOk,
    kNotNumber,    // not a decimal number, or trailing characters after it
    kNotFinite,    // "nan", "inf", "infinity" (from_chars accepts them)
    kOutOfRange,   // overflows a double; an underflow is not an error and gives zero
};

// Parses the whole of `token` as a decimal floating-point number; a leading '+' is accepted.
NumberStatus ParseNumber(std::string_view token, double& value);

// Parses the whole of `token` as a decimal integer; a leading '+' is accepted.
// Returns false for anything else, including values outside long long.
bool ParseInteger(std::string_view token, long long& value);

// Offset of the first byte that is not part of well-formed UTF-8 (overlong forms, surrogates and
// code points above U+10FFFF are rejected), or std::string_view::npos if all of `text` is valid.
size_t FindInvalidUtf8(std::string_view text);

// 1-based line number of byte `offset` of `text`.
int LineOfOffset(std::string_view text, size_t offset);

// `token` made safe to quote in a one-line message: control bytes replaced by '?', cut to a
// few dozen bytes without splitting a UTF-8 sequence.
std::string QuoteToken(std::string_view token);

// The whole file as bytes into `text`; on failure false, with strerror's text in `error`.
bool TryReadFile(const std::string& path, std::string& text, std::string& error);

// The whole file as bytes. Throws InputError(path, 0, "cannot open: <strerror>").
std::string ReadSceneFile(const std::string& path);

}  // namespace setmpi
