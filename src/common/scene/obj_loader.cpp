// Wavefront OBJ (+ .mtl) through tinyobjloader, one primitive per face (no triangulation).
//
// tinyobjloader is lenient where this program must not be: it turns "nan" and unparsable numbers
// into 0, only warns about out-of-range indices (and then hands them out), silently drops faces
// with fewer than three vertices and stores a face's vertex count in a byte. A pre-scan of the
// text therefore checks what it would let through, with line numbers, and records each face's
// line; tinyobjloader then does the parsing proper, from the same bytes.
#include <tiny_obj_loader.h>

#include <cctype>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/util/errors.h"
#include "common/scene/nff_text.h"
#include "common/scene/loaders.h"

namespace setmpi {
namespace {

constexpr size_t kMaxFaceVertices = 255;  // tinyobjloader's num_face_vertices is a byte

struct MtlLib {
    int line = 0;
    std::string file;
};

struct UseMtl {
    int line = 0;
    std::string name;
};

// What the pre-scan learns: one line per face in file order, and the material statements.
struct ObjScan {
    std::vector<int> faceLines;
    std::vector<MtlLib> mtlLibs;
    std::vector<UseMtl> useMtls;
};

bool IsObjSpace(char c) { return c == ' ' || c == '\t'; }

// Splits one line at spaces and tabs, as tinyobjloader does.
void SplitFields(std::string_view line, std::vector<std::string_view>& fields) {
    fields.clear();
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && IsObjSpace(line[i])) {
            ++i;
        }
        size_t start = i;
        while (i < line.size() && !IsObjSpace(line[i])) {
            ++i;
        }
        if (i > start) {
            fields.push_back(line.substr(start, i - start));
        }
    }
}

class ObjScanner {
public:
    ObjScanner(std::string_view text, const std::string& path) : text_(text), path_(path) {}

    ObjScan Run() {
        size_t nul = text_.find('\0');
        if (nul != std::string_view::npos) {
            Fail(LineOfOffset(text_, nul), "NUL byte, expected a text file");
        }
        std::vector<std::string_view> fields;
        size_t pos = 0;
        int line = 0;
        // Line ends as tinyobjloader's safeGetline sees them: "\n", "\r\n" or a lone "\r".
        while (pos < text_.size()) {
            ++line;
            size_t eol = pos;
            while (eol < text_.size() && text_[eol] != '\n' && text_[eol] != '\r') {
                ++eol;
            }
            std::string_view content = text_.substr(pos, eol - pos);
            pos = eol;
            if (pos < text_.size()) {
                pos += (text_[pos] == '\r' && pos + 1 < text_.size() && text_[pos + 1] == '\n')
                           ? 2
                           : 1;
            }
            SplitFields(content, fields);
            if (fields.empty() || fields[0][0] == '#') {
                continue;
            }
            std::string_view key = fields[0];
            if (key == "v") {
                CheckCoordinates(fields, line, "vertex");
                ++nV_;
            } else if (key == "vn") {
                CheckCoordinates(fields, line, "normal");
                ++nVn_;
            } else if (key == "vt") {
                ++nVt_;
            } else if (key == "f") {
                CheckFace(fields, line);
                scan_.faceLines.push_back(line);
            } else if (key == "usemtl") {
                if (fields.size() < 2) {
                    Fail(line, "expected a material name after 'usemtl'");
                }
                scan_.useMtls.push_back({line, std::string(fields[1])});
            } else if (key == "mtllib") {
                if (fields.size() < 2) {
                    Fail(line, "expected a file name after 'mtllib'");
                }
                for (size_t i = 1; i < fields.size(); ++i) {
                    scan_.mtlLibs.push_back({line, std::string(fields[i])});
                }
            }
        }
        // Positive indices may point forward (tinyobjloader checks them against the final
        // counts), so those beyond the count at their line are checked here, at the end.
        for (const Forward& f : forward_) {
            long long count = f.kind == 0 ? nV_ : f.kind == 1 ? nVt_ : nVn_;
            if (f.index > count) {
                Fail(f.line, std::string("face refers to ") + KindName(f.kind) + " " +
                                 std::to_string(f.index) + ", but the file has only " +
                                 std::to_string(count));
            }
        }
        return std::move(scan_);
    }

private:
    struct Forward {
        int line;
        int kind;  // 0 vertex, 1 texture coordinate, 2 normal
        long long index;
    };

    [[noreturn]] void Fail(int line, const std::string& message) const {
        throw InputError(path_, line, message);
    }

    static const char* KindName(int kind) {
        return kind == 0 ? "vertex" : kind == 1 ? "texture coordinate" : "normal";
    }

    void CheckCoordinates(const std::vector<std::string_view>& fields, int line,
                          const char* what) {
        if (fields.size() < 4) {
            Fail(line, std::string("expected 3 coordinates of ") + what + ", found " +
                           std::to_string(fields.size() - 1));
        }
        for (size_t i = 1; i <= 3; ++i) {
            double v = 0.0;
            switch (ParseNumber(fields[i], v)) {
                case NumberStatus::kOk:
                    // Tracing is in float relative to the scene box: beyond this the local
                    // coordinates would overflow.
                    if (std::fabs(v) > kMaxSceneCoordinate) {
                        Fail(line, std::string("coordinate ") + QuoteToken(fields[i]) + " of " +
                                       what + " is beyond the traceable range of +-1e30");
                    }
                    break;
                case NumberStatus::kNotFinite:
                    Fail(line, std::string("expected a finite coordinate of ") + what +
                                   ", found " + QuoteToken(fields[i]) +
                                   " (NaN and infinity are not allowed)");
                case NumberStatus::kOutOfRange:
                    Fail(line, std::string("coordinate ") + QuoteToken(fields[i]) + " of " +
                                   what + " overflows a double");
                case NumberStatus::kNotNumber:
                    Fail(line, std::string("expected a coordinate of ") + what + ", found " +
                                   QuoteToken(fields[i]));
            }
        }
    }

    // One index of a face reference; `part` may be empty only for an absent vt or vn.
    void CheckIndex(std::string_view part, std::string_view ref, int kind, int line) {
        long long idx = 0;
        if (!ParseInteger(part, idx) || idx < INT_MIN || idx > INT_MAX) {
            Fail(line, std::string("expected an integer ") + KindName(kind) + " index in " +
                           QuoteToken(ref) + " (v, v/vt, v//vn or v/vt/vn)");
        }
        long long count = kind == 0 ? nV_ : kind == 1 ? nVt_ : nVn_;
        if (idx == 0) {
            Fail(line, std::string(KindName(kind)) + " index 0 in " + QuoteToken(ref) +
                           ", expected indices from 1 (or negative, counting back)");
        }
        if (idx < 0 && count + idx < 0) {
            Fail(line, std::string("relative ") + KindName(kind) + " index " +
                           std::to_string(idx) + " in " + QuoteToken(ref) +
                           " reaches before the first " + KindName(kind) + " (only " +
                           std::to_string(count) + " so far)");
        }
        if (idx > count) {
            forward_.push_back({line, kind, idx});
        }
    }

    void CheckFace(const std::vector<std::string_view>& fields, int line) {
        size_t n = fields.size() - 1;
        if (n < 3) {
            Fail(line, "face has " + std::to_string(n) + " vertices, expected at least 3");
        }
        if (n > kMaxFaceVertices) {
            Fail(line, "face has " + std::to_string(n) + " vertices, at most " +
                           std::to_string(kMaxFaceVertices) + " are supported");
        }
        for (size_t i = 1; i <= n; ++i) {
            std::string_view ref = fields[i];
            size_t s1 = ref.find('/');
            if (s1 == std::string_view::npos) {
                CheckIndex(ref, ref, 0, line);
                continue;
            }
            CheckIndex(ref.substr(0, s1), ref, 0, line);
            std::string_view rest = ref.substr(s1 + 1);
            size_t s2 = rest.find('/');
            std::string_view vt = rest.substr(0, s2);
            if (s2 == std::string_view::npos) {
                CheckIndex(vt, ref, 1, line);
                continue;
            }
            std::string_view vn = rest.substr(s2 + 1);
            if (!vt.empty()) {
                CheckIndex(vt, ref, 1, line);
            }
            if (vn.find('/') != std::string_view::npos) {
                Fail(line, "expected a vertex reference (v, v/vt, v//vn or v/vt/vn), found " +
                               QuoteToken(ref));
            }
            CheckIndex(vn, ref, 2, line);
        }
    }

    std::string_view text_;
    const std::string& path_;
    ObjScan scan_;
    std::vector<Forward> forward_;
    long long nV_ = 0;
    long long nVt_ = 0;
    long long nVn_ = 0;
};

// Names of the .mtl materials that give a Kd; tinyobjloader does not say which did.
std::set<std::string> MaterialsWithKd(const std::string& mtlText) {
    std::set<std::string> names;
    std::string current;
    std::vector<std::string_view> fields;
    std::string_view text = mtlText;
    size_t pos = 0;
    while (pos < text.size()) {
        size_t eol = text.find_first_of("\r\n", pos);
        if (eol == std::string_view::npos) {
            eol = text.size();
        }
        std::string_view line = text.substr(pos, eol - pos);
        pos = eol + 1;
        SplitFields(line, fields);
        if (fields.empty()) {
            continue;
        }
        if (fields[0] == "newmtl") {
            // tinyobjloader takes the rest of the line after "newmtl " as the name.
            size_t start = line.find("newmtl") + 7;
            std::string_view name = start < line.size() ? line.substr(start) : std::string_view();
            while (!name.empty() && IsObjSpace(name.back())) {
                name.remove_suffix(1);
            }
            current = std::string(name);
        } else if (fields[0] == "Kd") {
            names.insert(current);
        }
    }
    return names;
}

std::string DirectoryOf(const std::string& path) {
    size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// The line a tinyobjloader message names ("... line 12.)"), or 0.
int LineInMessage(const std::string& message) {
    size_t at = message.find("line ");
    if (at == std::string::npos) {
        return 0;
    }
    long long line = 0;
    size_t i = at + 5;
    while (i < message.size() && std::isdigit(static_cast<unsigned char>(message[i])) &&
           line < INT_MAX / 10) {
        line = line * 10 + (message[i] - '0');
        ++i;
    }
    return static_cast<int>(line);
}

std::string OneLine(std::string message) {
    while (!message.empty() && (message.back() == '\n' || message.back() == '\r')) {
        message.pop_back();
    }
    for (char& c : message) {
        if (c == '\n' || c == '\r') {
            c = ' ';
        }
    }
    return message;
}

Material ConvertMaterial(const tinyobj::material_t& m, bool hasKd) {
    Material out;
    if (hasKd) {
        out.color = Vec3(static_cast<float>(m.diffuse[0]), static_cast<float>(m.diffuse[1]),
                         static_cast<float>(m.diffuse[2]));
        out.kd = 1.0f;
    } else {
        // No diffuse colour given: a light grey rather than tinyobjloader's black.
        out.color = Vec3(1.0f);
        out.kd = 0.8f;
    }
    out.ks = static_cast<float>((m.specular[0] + m.specular[1] + m.specular[2]) / 3);
    out.shine = static_cast<float>(m.shininess);
    // tinyobjloader has already turned Tr into d (d = 1 - Tr).
    out.transmittance = static_cast<float>(1 - m.dissolve);
    out.ior = static_cast<float>(m.ior);
    return out;
}

}  // namespace

SceneDesc LoadObj(const std::string& path) {
    const std::string text = ReadSceneFile(path);
    ObjScan scan = ObjScanner(text, path).Run();
    if (scan.faceLines.empty()) {
        throw InputError(path, 0, "no faces, expected at least one 'f' line");
    }

    // The material libraries, read here so that a missing one is named with its mtllib line.
    std::string mtlText;
    std::set<std::string> loaded;
    for (const MtlLib& lib : scan.mtlLibs) {
        std::string mtlPath = lib.file[0] == '/' ? lib.file : DirectoryOf(path) + lib.file;
        if (!loaded.insert(mtlPath).second) {
            continue;
        }
        std::string libText;
        std::string error;
        if (!TryReadFile(mtlPath, libText, error)) {
            throw InputError(path, lib.line, "material library " + QuoteToken(lib.file) +
                                                 " (" + mtlPath + "): cannot open: " + error);
        }
        mtlText += libText;
        mtlText += '\n';
    }

    tinyobj::ObjReaderConfig config;
    config.triangulate = false;  // one primitive per face, as primitive ids require
    config.vertex_color = false;
    tinyobj::ObjReader reader;
    if (!reader.ParseFromString(text, mtlText, config)) {
        std::string message = OneLine(reader.Error());
        throw InputError(path, LineInMessage(message),
                         message.empty() ? "tinyobjloader failed without a message" : message);
    }
    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    const std::vector<tinyobj::material_t>& materials = reader.GetMaterials();

    SceneDesc scene;
    scene.path = path;
    scene.hasView = false;  // the program places a default camera and light
    std::set<std::string> withKd = MaterialsWithKd(mtlText);
    for (const tinyobj::material_t& m : materials) {
        scene.materials.push_back(ConvertMaterial(m, withKd.count(m.name) > 0));
    }
    if (!scan.mtlLibs.empty()) {
        // Without any mtllib, usemtl names mean nothing and the faces keep the default.
        std::set<std::string> names;
        for (const tinyobj::material_t& m : materials) {
            names.insert(m.name);
        }
        for (const UseMtl& use : scan.useMtls) {
            if (names.count(use.name) == 0) {
                throw InputError(path, use.line,
                                 "usemtl " + QuoteToken(use.name) +
                                     ": no such material in the material libraries");
            }
        }
    }
    int defaultMaterial = -1;

    const size_t nVertices = attrib.vertices.size() / 3;
    const size_t nNormals = attrib.normals.size() / 3;
    for (tinyobj::real_t v : attrib.vertices) {
        if (!std::isfinite(v)) {
            throw InputError(path, 0, "a vertex coordinate is not finite");
        }
    }
    size_t faceId = 0;
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
        const tinyobj::mesh_t& mesh = shape.mesh;
        size_t offset = 0;
        for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f, ++faceId) {
            const int line = faceId < scan.faceLines.size() ? scan.faceLines[faceId] : 0;
            const size_t n = mesh.num_face_vertices[f];
            if (n < 3 || offset + n > mesh.indices.size()) {
                throw InputError(path, line, "face has " + std::to_string(n) +
                                                 " vertices, expected at least 3");
            }
            PolygonDesc poly;
            poly.vertices.reserve(n);
            bool allNormals = true;
            for (size_t k = 0; k < n; ++k) {
                const tinyobj::index_t& idx = mesh.indices[offset + k];
                if (idx.vertex_index < 0 || static_cast<size_t>(idx.vertex_index) >= nVertices) {
                    throw InputError(path, line, "face refers to a vertex that does not exist");
                }
                const tinyobj::real_t* p = &attrib.vertices[3 * static_cast<size_t>(idx.vertex_index)];
                poly.vertices.emplace_back(p[0], p[1], p[2]);
                allNormals = allNormals && idx.normal_index >= 0 &&
                             static_cast<size_t>(idx.normal_index) < nNormals;
            }
            if (allNormals) {
                poly.normals.reserve(n);
                for (size_t k = 0; k < n; ++k) {
                    const auto ni = static_cast<size_t>(mesh.indices[offset + k].normal_index);
                    const tinyobj::real_t* q = &attrib.normals[3 * ni];
                    poly.normals.emplace_back(q[0], q[1], q[2]);
                }
            }
            offset += n;

            int material = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
            if (material < 0 || static_cast<size_t>(material) >= materials.size()) {
                if (defaultMaterial < 0) {
                    Material m;
                    m.kd = 0.8f;
                    defaultMaterial = static_cast<int>(scene.materials.size());
                    scene.materials.push_back(m);
                }
                material = defaultMaterial;
            }
            PrimDesc prim;
            prim.kind = n == 3 ? PrimKind::kTriangle : PrimKind::kPolygon;
            prim.index = static_cast<uint32_t>(scene.polygons.size());
            prim.material = static_cast<uint32_t>(material);
            prim.line = line;
            scene.prims.push_back(prim);
            scene.polygons.push_back(std::move(poly));
        }
    }
    if (faceId != scan.faceLines.size()) {
        // The pre-scan and tinyobjloader disagree about what is a face; ids would be wrong.
        throw InputError(path, 0, "found " + std::to_string(scan.faceLines.size()) +
                                      " face lines but tinyobjloader returned " +
                                      std::to_string(faceId) + " faces");
    }
    return scene;
}

}  // namespace setmpi
