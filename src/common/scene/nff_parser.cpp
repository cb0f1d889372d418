// NFF (docs/NFF.TXT) read by tokens over the whole text in memory: the SPD generators put a
// cone's two records on the `c` line while NFF.TXT puts them on the next two lines, and `v`'s
// keywords may share a line or not, so line breaks carry no meaning except for `#` comments and
// messages. The parser is fuzzed: every loop consumes input and no allocation is sized by a count
// the rest of the file could not back.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>

#include "common/util/errors.h"
#include "common/scene/nff_text.h"
#include "common/scene/loaders.h"

namespace setmpi {

namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// For a decimal number that from_chars found out of range: true if it overflows, false if it
// underflows. from_chars reports both alike; the sign of the number's decimal magnitude tells
// them apart without strtod (whose decimal point follows the locale).
bool Overflows(std::string_view t) {
    size_t i = 0;
    if (i < t.size() && (t[i] == '-' || t[i] == '+')) {
        ++i;
    }
    long long intDigits = 0;  // significant digits before the point
    long long fracZeros = 0;  // zeros after the point before the first non-zero digit
    bool nonZero = false;
    for (; i < t.size() && IsDigit(t[i]); ++i) {
        nonZero = nonZero || t[i] != '0';
        intDigits += nonZero;
    }
    if (i < t.size() && t[i] == '.') {
        for (++i; i < t.size() && IsDigit(t[i]); ++i) {
            if (!nonZero) {
                nonZero = t[i] != '0';
                fracZeros += !nonZero;
            }
        }
    }
    long long exponent = 0;
    if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
        ++i;
        bool negative = i < t.size() && t[i] == '-';
        if (i < t.size() && (t[i] == '-' || t[i] == '+')) {
            ++i;
        }
        for (; i < t.size() && IsDigit(t[i]); ++i) {
            exponent = std::min(exponent * 10 + (t[i] - '0'), 1000000000LL);
        }
        exponent = negative ? -exponent : exponent;
    }
    return (intDigits > 0 ? exponent + intDigits : exponent - fracZeros) > 0;
}

}  // namespace

NumberStatus ParseNumber(std::string_view token, double& value) {
    const char* first = token.data();
    const char* last = first + token.size();
    // from_chars rejects a leading '+', which printf-style writers may emit.
    if (last - first >= 2 && first[0] == '+' && first[1] != '-' && first[1] != '+') {
        ++first;
    }
    auto [ptr, ec] = std::from_chars(first, last, value, std::chars_format::general);
    if (ec == std::errc::invalid_argument || ptr != last) {
        return NumberStatus::kNotNumber;
    }
    if (ec == std::errc::result_out_of_range) {
        // The magnitude is beyond 1e308 or below 1e-324: overflow is an error, underflow is zero.
        std::string_view digits(first, static_cast<size_t>(last - first));
        if (Overflows(digits)) {
            return NumberStatus::kOutOfRange;
        }
        value = digits[0] == '-' ? -0.0 : 0.0;
        return NumberStatus::kOk;
    }
    if (!std::isfinite(value)) {
        return NumberStatus::kNotFinite;
    }
    return NumberStatus::kOk;
}

bool ParseInteger(std::string_view token, long long& value) {
    const char* first = token.data();
    const char* last = first + token.size();
    if (last - first >= 2 && first[0] == '+' && first[1] >= '0' && first[1] <= '9') {
        ++first;
    }
    auto [ptr, ec] = std::from_chars(first, last, value);
    return ec == std::errc() && ptr == last;
}

size_t FindInvalidUtf8(std::string_view text) {
    const auto* s = reinterpret_cast<const unsigned char*>(text.data());
    size_t n = text.size();
    size_t i = 0;
    while (i < n) {
        // Scene files are almost all ASCII: skip it eight bytes at a time.
        if (n - i >= 8) {
            uint64_t word;
            std::memcpy(&word, s + i, 8);
            if ((word & 0x8080808080808080ull) == 0) {
                i += 8;
                continue;
            }
        }
        unsigned char c = s[i];
        if (c < 0x80) {
            ++i;
            continue;
        }
        // Unicode Table 3-7: the well-formed sequences; the second byte's range excludes
        // overlong forms (E0, F0), surrogates (ED) and code points above U+10FFFF (F4).
        size_t len = 0;
        unsigned char lo = 0x80;
        unsigned char hi = 0xBF;
        if (c >= 0xC2 && c <= 0xDF) {
            len = 2;
        } else if (c == 0xE0) {
            len = 3;
            lo = 0xA0;
        } else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) {
            len = 3;
        } else if (c == 0xED) {
            len = 3;
            hi = 0x9F;
        } else if (c == 0xF0) {
            len = 4;
            lo = 0x90;
        } else if (c >= 0xF1 && c <= 0xF3) {
            len = 4;
        } else if (c == 0xF4) {
            len = 4;
            hi = 0x8F;
        } else {
            return i;
        }
        if (n - i < len || s[i + 1] < lo || s[i + 1] > hi) {
            return i;
        }
        for (size_t k = 2; k < len; ++k) {
            if (s[i + k] < 0x80 || s[i + k] > 0xBF) {
                return i;
            }
        }
        i += len;
    }
    return std::string_view::npos;
}

int LineOfOffset(std::string_view text, size_t offset) {
    offset = std::min(offset, text.size());
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
}

std::string QuoteToken(std::string_view token) {
    constexpr size_t kMaxBytes = 32;
    bool cut = token.size() > kMaxBytes;
    if (cut) {
        size_t end = kMaxBytes;
        // Back up over continuation bytes so a multi-byte character is not split.
        while (end > 0 && (static_cast<unsigned char>(token[end]) & 0xC0) == 0x80) {
            --end;
        }
        token = token.substr(0, end);
    }
    std::string out = "'";
    for (char ch : token) {
        auto c = static_cast<unsigned char>(ch);
        out += (c < 0x20 || c == 0x7F) ? '?' : ch;
    }
    out += cut ? "...'" : "'";
    return out;
}

namespace {

struct Token {
    std::string_view text;
    int line = 0;
};

// Splits the text into whitespace-separated tokens, dropping `#` comments and counting lines.
class Tokenizer {
public:
    explicit Tokenizer(std::string_view text)
        : pos_(text.data()), end_(text.data() + text.size()) {}

    bool Next(Token& token) {
        if (havePeek_) {
            havePeek_ = false;
            token = peek_;
            return true;
        }
        return Scan(token);
    }

    // The next token without consuming it, or nullptr at the end of the input.
    const Token* Peek() {
        if (!havePeek_) {
            havePeek_ = Scan(peek_);
        }
        return havePeek_ ? &peek_ : nullptr;
    }

    // An upper bound on the tokens still to come: each needs a byte and a separator.
    size_t MaxTokensLeft() const {
        const char* from = havePeek_ ? peek_.text.data() : pos_;
        return (static_cast<size_t>(end_ - from) + 1) / 2;
    }

private:
    static bool IsSpace(char c) {
        return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
    }

    bool Scan(Token& token) {
        const char* p = pos_;
        while (p < end_) {
            char c = *p;
            if (c == '\n') {
                ++line_;
                ++p;
            } else if (IsSpace(c)) {
                ++p;
            } else if (c == '#') {
                // A comment runs to the end of the line; the '\n' is counted above.
                const void* nl = std::memchr(p, '\n', static_cast<size_t>(end_ - p));
                p = nl ? static_cast<const char*>(nl) : end_;
            } else {
                break;
            }
        }
        if (p == end_) {
            pos_ = p;
            return false;
        }
        const char* start = p;
        while (p < end_ && !IsSpace(*p) && *p != '#') {
            ++p;
        }
        token.text = std::string_view(start, static_cast<size_t>(p - start));
        token.line = line_;
        pos_ = p;
        return true;
    }

    const char* pos_;
    const char* end_;
    int line_ = 1;
    bool havePeek_ = false;
    Token peek_;
};

constexpr long long kMaxPolygonVertices = 1000000;
constexpr long long kMaxResolution = 100000;

bool IsEntityKeyword(std::string_view t) {
    return t == "v" || t == "b" || t == "l" || t == "f" || t == "c" || t == "s" || t == "p" ||
           t == "pp";
}

// A keyword that starts the next record: an entity or one of the view's parameters.
bool IsRecordKeyword(std::string_view t) {
    return IsEntityKeyword(t) || t == "from" || t == "at" || t == "up" || t == "angle" ||
           t == "hither" || t == "resolution";
}

std::string Plural(long long n, const char* noun) {
    return std::to_string(n) + " more " + noun + (n == 1 ? "" : "s");
}

std::string FormatNumber(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

class NffParser {
public:
    NffParser(std::string_view text, const std::string& name) : tok_(text), name_(name) {
        scene_.path = name;
    }

    SceneDesc Parse() {
        Token kw;
        bool any = false;
        while (tok_.Next(kw)) {
            any = true;
            lastLine_ = kw.line;
            if (kw.text == "s") {
                ParseSphere(kw);
            } else if (kw.text == "p") {
                ParsePolygon(kw, false);
            } else if (kw.text == "pp") {
                ParsePolygon(kw, true);
            } else if (kw.text == "c") {
                ParseCone(kw);
            } else if (kw.text == "f") {
                ParseMaterial(kw);
            } else if (kw.text == "l") {
                ParseLight(kw);
            } else if (kw.text == "b") {
                ParseBackground(kw);
            } else if (kw.text == "v") {
                ParseView(kw);
            } else {
                UnknownEntity(kw);
            }
        }
        if (!any) {
            Fail(1, "empty file: expected NFF entities (v, b, l, f, c, s, p, pp)");
        }
        if (!scene_.hasView) {
            Fail(firstPrimLine_ > 0 ? firstPrimLine_ : 1,
                 "no view: expected a 'v' entity (from, at, up, angle, hither, resolution)" +
                     std::string(firstPrimLine_ > 0 ? " before the first primitive" : ""));
        }
        return std::move(scene_);
    }

private:
    [[noreturn]] void Fail(int line, const std::string& message) const {
        throw InputError(name_, line, message);
    }

    // Reads one number of the record that started at `recordLine`; `expected` builds the
    // description only when there is an error to report. Missing data (the end of the file or
    // the next entity's keyword) is reported at the record's line, a malformed token at its own.
    template <typename Expected>
    double Number(int recordLine, Expected&& expected) {
        Token t;
        if (!tok_.Next(t)) {
            Fail(recordLine, "expected " + expected() + ", found end of file");
        }
        lastLine_ = t.line;
        double v = 0.0;
        switch (ParseNumber(t.text, v)) {
            case NumberStatus::kOk:
                return v;
            case NumberStatus::kNotFinite:
                Fail(t.line, "expected " + expected() + ", found " + QuoteToken(t.text) +
                                 " (NaN and infinity are not allowed)");
            case NumberStatus::kOutOfRange:
                Fail(t.line, "expected " + expected() + ", found " + QuoteToken(t.text) +
                                 ", which overflows a double");
            case NumberStatus::kNotNumber:
                break;
        }
        if (IsRecordKeyword(t.text)) {
            Fail(recordLine, "expected " + expected() + ", found the next entity " +
                                 QuoteToken(t.text) + " at line " + std::to_string(t.line));
        }
        Fail(t.line, "expected " + expected() + ", found " + QuoteToken(t.text));
    }

    // `n` numbers of a fixed-size record, e.g. entity "sphere", format "s x y z radius".
    void Numbers(double* out, int n, int recordLine, const char* entity, const char* format) {
        for (int k = 0; k < n; ++k) {
            out[k] = Number(recordLine, [&] {
                return Plural(n - k, "number") + " of " + entity + " started at line " +
                       std::to_string(recordLine) + " (" + format + ")";
            });
        }
    }

    uint32_t CurrentMaterial() {
        // NFF.TXT gives no colour before the first `f`; the primitives still need one.
        if (scene_.materials.empty()) {
            scene_.materials.push_back(Material{});
        }
        return static_cast<uint32_t>(scene_.materials.size() - 1);
    }

    void AddPrim(PrimKind kind, size_t index, int line) {
        if (firstPrimLine_ == 0) {
            firstPrimLine_ = line;
        }
        PrimDesc prim;
        prim.kind = kind;
        prim.index = static_cast<uint32_t>(index);
        prim.material = CurrentMaterial();
        prim.line = line;
        scene_.prims.push_back(prim);
    }

    void ParseSphere(const Token& kw) {
        double v[4];
        Numbers(v, 4, kw.line, "sphere", "s x y z radius");
        if (v[3] == 0.0) {
            Fail(lastLine_, "sphere started at line " + std::to_string(kw.line) +
                                " has radius zero, expected a non-zero radius");
        }
        SphereDesc s;
        s.center = DVec3(v[0], v[1], v[2]);
        s.radius = v[3];
        AddPrim(PrimKind::kSphere, scene_.spheres.size(), kw.line);
        scene_.spheres.push_back(s);
    }

    void ParseCone(const Token& kw) {
        double v[8];
        Numbers(v, 8, kw.line, "cone", "c base-x base-y base-z base-radius apex-x apex-y "
                                        "apex-z apex-radius");
        ConeDesc c;
        c.base = DVec3(v[0], v[1], v[2]);
        c.baseRadius = v[3];
        c.apex = DVec3(v[4], v[5], v[6]);
        c.apexRadius = v[7];
        // One zero radius is a cone coming to a point; both zero is a line with no surface.
        if (c.baseRadius == 0.0 && c.apexRadius == 0.0) {
            Fail(kw.line, "cone has both radii zero, expected at least one non-zero radius");
        }
        if (c.base == c.apex) {
            Fail(kw.line, "cone's base and apex coincide, expected distinct points (NFF.TXT)");
        }
        AddPrim(PrimKind::kCone, scene_.cones.size(), kw.line);
        scene_.cones.push_back(c);
    }

    void ParsePolygon(const Token& kw, bool patch) {
        // Built only for messages: a file may hold a hundred thousand polygons.
        auto started = [&] {
            return std::string(patch ? "patch" : "polygon") + " started at line " +
                   std::to_string(kw.line);
        };
        Token countTok;
        if (!tok_.Next(countTok)) {
            Fail(kw.line, "expected the vertex count of " + started() + ", found end of file");
        }
        lastLine_ = countTok.line;
        long long n = 0;
        if (!ParseInteger(countTok.text, n)) {
            if (IsEntityKeyword(countTok.text)) {
                Fail(kw.line, "expected the vertex count of " + started() +
                                  ", found the next entity " + QuoteToken(countTok.text));
            }
            Fail(countTok.line, "expected an integer vertex count of " + started() +
                                    ", found " + QuoteToken(countTok.text));
        }
        if (n < 3) {
            Fail(countTok.line, started() + " has " + std::to_string(n) +
                                    " vertices, expected at least 3");
        }
        if (n > kMaxPolygonVertices) {
            Fail(countTok.line, started() + " declares " + std::to_string(n) +
                                    " vertices, above the limit of " +
                                    std::to_string(kMaxPolygonVertices));
        }
        const long long perVertex = patch ? 6 : 3;
        const auto maxLeft = static_cast<long long>(tok_.MaxTokensLeft());
        if (n * perVertex > maxLeft) {
            // Checked before reserving, so a forged count cannot allocate more than the file.
            Fail(countTok.line, started() + " declares " + std::to_string(n) +
                                    " vertices, but the rest of the file holds at most " +
                                    std::to_string(maxLeft) + " numbers, expected " +
                                    std::to_string(perVertex) + " per vertex");
        }
        const char* what = patch ? "vertex and normal coordinate" : "vertex coordinate";
        const long long total = n * perVertex;
        PolygonDesc poly;
        poly.vertices.reserve(static_cast<size_t>(n));
        if (patch) {
            poly.normals.reserve(static_cast<size_t>(n));
        }
        long long done = 0;
        auto next = [&] {
            double v =
                Number(kw.line, [&] { return Plural(total - done, what) + " of " + started(); });
            ++done;
            return v;
        };
        for (long long i = 0; i < n; ++i) {
            double x = next();
            double y = next();
            double z = next();
            poly.vertices.emplace_back(x, y, z);
            if (patch) {
                double nx = next();
                double ny = next();
                double nz = next();
                poly.normals.emplace_back(nx, ny, nz);
            }
        }
        // Zero-area polygons are legal here; BuildScene drops them with a warning.
        AddPrim(n == 3 ? PrimKind::kTriangle : PrimKind::kPolygon, scene_.polygons.size(),
                kw.line);
        scene_.polygons.push_back(std::move(poly));
    }

    void ParseMaterial(const Token& kw) {
        double v[8];
        Numbers(v, 8, kw.line, "fill material", "f red green blue Kd Ks Shine T ior");
        Material m;
        m.color = Vec3(static_cast<float>(v[0]), static_cast<float>(v[1]),
                       static_cast<float>(v[2]));
        m.kd = static_cast<float>(v[3]);
        m.ks = static_cast<float>(v[4]);
        m.shine = static_cast<float>(v[5]);
        m.transmittance = static_cast<float>(v[6]);
        m.ior = static_cast<float>(v[7]);
        scene_.materials.push_back(m);
    }

    void ParseLight(const Token& kw) {
        double v[3];
        Numbers(v, 3, kw.line, "light", "l x y z [r g b]");
        LightDesc light;
        light.position = DVec3(v[0], v[1], v[2]);
        // The colour is optional, and only a number can start it: every entity begins with a
        // keyword. "nan" counts as a number here so that it is rejected rather than taken for
        // an unknown entity.
        double ignored = 0.0;
        const Token* t = tok_.Peek();
        if (t && ParseNumber(t->text, ignored) != NumberStatus::kNotNumber) {
            double c[3];
            Numbers(c, 3, kw.line, "light colour", "l x y z [r g b]");
            light.color = Vec3(static_cast<float>(c[0]), static_cast<float>(c[1]),
                               static_cast<float>(c[2]));
            light.hasColor = true;
        }
        scene_.lights.push_back(light);
    }

    void ParseBackground(const Token& kw) {
        double v[3];
        Numbers(v, 3, kw.line, "background", "b red green blue");
        scene_.background =
            Vec3(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
    }

    int Resolution(int keyLine, const std::string& started) {
        Token t;
        bool have = tok_.Next(t);
        long long v = 0;
        if (have && ParseInteger(t.text, v) && v >= 1 && v <= kMaxResolution) {
            lastLine_ = t.line;
            return static_cast<int>(v);
        }
        std::string message = "expected a positive integer resolution up to " +
                              std::to_string(kMaxResolution) + " (resolution xres yres)" +
                              started + ", found ";
        if (!have) {
            Fail(keyLine, message + "end of file");
        }
        Fail(IsRecordKeyword(t.text) ? keyLine : t.line, message + QuoteToken(t.text));
    }

    void ParseView(const Token& kw) {
        if (scene_.hasView) {
            Fail(kw.line, "second view 'v' (the first is at line " + std::to_string(viewLine_) +
                              "), expected one view per file");
        }
        static constexpr std::string_view kKeys[] = {"from",  "at",     "up",
                                                     "angle", "hither", "resolution"};
        enum { kFrom, kAt, kUp, kAngle, kHither, kResolution, kNumKeys };
        int seenAt[kNumKeys] = {};
        CameraDesc& cam = scene_.camera;
        const std::string started = " of view started at line " + std::to_string(kw.line);
        while (const Token* t = tok_.Peek()) {
            int key = 0;
            while (key < kNumKeys && t->text != kKeys[key]) {
                ++key;
            }
            if (key == kNumKeys) {
                break;
            }
            Token keyTok;
            tok_.Next(keyTok);
            lastLine_ = keyTok.line;
            if (seenAt[key]) {
                Fail(keyTok.line, "'" + std::string(kKeys[key]) + "' given twice" + started +
                                      " (first at line " + std::to_string(seenAt[key]) + ")");
            }
            seenAt[key] = keyTok.line;
            double v[3];
            switch (key) {
                case kFrom:
                    Numbers(v, 3, keyTok.line, "'from'", "from x y z");
                    cam.from = DVec3(v[0], v[1], v[2]);
                    break;
                case kAt:
                    Numbers(v, 3, keyTok.line, "'at'", "at x y z");
                    cam.at = DVec3(v[0], v[1], v[2]);
                    break;
                case kUp:
                    Numbers(v, 3, keyTok.line, "'up'", "up x y z");
                    cam.up = DVec3(v[0], v[1], v[2]);
                    break;
                case kAngle:
                    Numbers(v, 1, keyTok.line, "'angle'", "angle degrees");
                    if (!(v[0] > 0.0 && v[0] < 180.0)) {
                        Fail(lastLine_, "expected a view angle strictly between 0 and 180 "
                                        "degrees, found " + FormatNumber(v[0]));
                    }
                    cam.angleDeg = v[0];
                    break;
                case kHither:
                    Numbers(v, 1, keyTok.line, "'hither'", "hither distance");
                    cam.hither = v[0];
                    break;
                case kResolution:
                    cam.width = Resolution(keyTok.line, started);
                    cam.height = Resolution(keyTok.line, started);
                    break;
                default:
                    break;
            }
        }
        // NFF.TXT lists all six; hither is only needed by hidden-surface programs, and `hither`
        // never clips here, so a view without it keeps 0.
        for (int key : {kFrom, kAt, kUp, kAngle, kResolution}) {
            if (!seenAt[key]) {
                // A misspelt keyword is reported where it is; a missing one at the `v`.
                const Token* t = tok_.Peek();
                Fail(t && !IsEntityKeyword(t->text) ? t->line : kw.line,
                     "expected '" + std::string(kKeys[key]) + "'" + started +
                         " (v from at up angle hither resolution), found " +
                         (t ? QuoteToken(t->text) : std::string("end of file")));
            }
        }
        if (cam.from == cam.at) {
            Fail(seenAt[kAt], "'from' and 'at' coincide" + started +
                                  ", expected distinct points to give a view direction");
        }
        if (glm::cross(cam.at - cam.from, cam.up) == DVec3(0.0)) {
            Fail(seenAt[kUp], "'up' is zero or parallel to the view direction" + started);
        }
        scene_.hasView = true;
        viewLine_ = kw.line;
    }

    [[noreturn]] void UnknownEntity(const Token& kw) {
        double ignored = 0.0;
        if (ParseNumber(kw.text, ignored) != NumberStatus::kNotNumber) {
            Fail(kw.line, "expected an entity keyword (v, b, l, f, c, s, p, pp), found the "
                          "number " + QuoteToken(kw.text) +
                              ", one too many for the entity before it");
        }
        Fail(kw.line, "unknown entity " + QuoteToken(kw.text) +
                          ", expected one of v, b, l, f, c, s, p, pp");
    }

    Tokenizer tok_;
    const std::string& name_;
    SceneDesc scene_;
    int lastLine_ = 1;       // line of the last token consumed
    int firstPrimLine_ = 0;  // 0 until the first primitive
    int viewLine_ = 0;
};

}  // namespace

SceneDesc ParseNff(std::string_view text, const std::string& name) {
    size_t bad = FindInvalidUtf8(text);
    if (bad != std::string_view::npos) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned char>(text[bad]));
        throw InputError(name, LineOfOffset(text, bad),
                         std::string("invalid UTF-8 (byte ") + hex +
                             "), expected a text file in UTF-8 or ASCII");
    }
    // A UTF-8 byte order mark is not part of the first keyword.
    if (text.substr(0, 3) == "\xEF\xBB\xBF") {
        text.remove_prefix(3);
    }
    return NffParser(text, name).Parse();
}

}  // namespace setmpi
