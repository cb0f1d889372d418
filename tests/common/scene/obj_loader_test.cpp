// Tests of src/common/scene/obj_loader.cpp: faces as single primitives (no triangulation), relative
// indices, CRLF and tabs, normals, .mtl materials, errors with their lines, and every OBJ in
// ../shared/scenes/real against the counts in its SOURCES.md.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "common/util/errors.h"
#include "common/scene/loaders.h"

namespace setmpi {
namespace {

namespace fs = std::filesystem;

class ObjLoader : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               (std::string("set_obj_test_") + info->test_suite_name() + "_" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string Write(const std::string& name, const std::string& text) {
        fs::path p = dir_ / name;
        std::ofstream(p, std::ios::binary) << text;
        return p.string();
    }

    SceneDesc Load(const std::string& text) { return LoadObj(Write("test.obj", text)); }

    // Loading `text` must throw InputError at `line` with `fragment` in the one-line message.
    void ExpectError(const std::string& text, int line, const std::string& fragment = "") {
        SCOPED_TRACE(text.substr(0, 200));
        std::string path = Write("bad.obj", text);
        try {
            LoadObj(path);
            ADD_FAILURE() << "no InputError";
        } catch (const InputError& e) {
            std::string what = e.what();
            EXPECT_EQ(e.File(), path);
            EXPECT_EQ(e.Line(), line) << what;
            // Line 0 is the file as a whole: the message names no line.
            const std::string where = line > 0 ? ":" + std::to_string(line) + ":" : path + ": ";
            EXPECT_NE(what.find(where), std::string::npos) << what;
            EXPECT_EQ(what.find('\n'), std::string::npos) << "message is not one line: " << what;
            if (!fragment.empty()) {
                EXPECT_NE(what.find(fragment), std::string::npos) << what;
            }
        }
    }

    fs::path dir_;
};

void ExpectVec(const DVec3& v, double x, double y, double z) {
    EXPECT_DOUBLE_EQ(v.x, x);
    EXPECT_DOUBLE_EQ(v.y, y);
    EXPECT_DOUBLE_EQ(v.z, z);
}

const char* const kFourVertices =
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0\n";

TEST_F(ObjLoader, TrianglesAndQuadsStayOnePrimitiveEach) {
    SceneDesc s = Load(std::string("# a square and a triangle\n") + kFourVertices +
                       "f 1 2 3 4\n"   // line 6
                       "\n"
                       "f 1 2 3\n");  // line 8
    ASSERT_EQ(s.prims.size(), 2u);
    ASSERT_EQ(s.polygons.size(), 2u);
    EXPECT_EQ(s.prims[0].kind, PrimKind::kPolygon);
    EXPECT_EQ(s.prims[1].kind, PrimKind::kTriangle);
    EXPECT_EQ(s.prims[0].index, 0u);
    EXPECT_EQ(s.prims[1].index, 1u);
    EXPECT_EQ(s.prims[0].line, 6);
    EXPECT_EQ(s.prims[1].line, 8);
    ASSERT_EQ(s.polygons[0].vertices.size(), 4u);
    ExpectVec(s.polygons[0].vertices[2], 1, 1, 0);
    ExpectVec(s.polygons[0].vertices[3], 0, 1, 0);
    EXPECT_TRUE(s.polygons[0].normals.empty());
    EXPECT_FALSE(s.hasView);
    EXPECT_TRUE(s.lights.empty());
    EXPECT_TRUE(s.spheres.empty());
    EXPECT_TRUE(s.cones.empty());
}

TEST_F(ObjLoader, NegativeIndicesCountBack) {
    SceneDesc s = Load(std::string("v 9 9 9\n") + kFourVertices + "f -4 -3 -2 -1\nf 1 -1 -2\n");
    ASSERT_EQ(s.polygons.size(), 2u);
    ExpectVec(s.polygons[0].vertices[0], 0, 0, 0);
    ExpectVec(s.polygons[0].vertices[3], 0, 1, 0);
    ExpectVec(s.polygons[1].vertices[0], 9, 9, 9);
    ExpectVec(s.polygons[1].vertices[1], 0, 1, 0);
}

TEST_F(ObjLoader, CrlfTabsAndGroups) {
    Write("crlf.mtl", "newmtl red\r\n\tKd\t1 0 0\r\n");
    SceneDesc s = Load("mtllib crlf.mtl\r\ng one\r\nv\t0 0 0\r\nv 1\t0 0\r\nv 0 1 0\r\n"
                       "usemtl red\r\nf\t1 2\t3\r\ng two\r\nf 3 2 1\r\n");
    ASSERT_EQ(s.prims.size(), 2u);
    ExpectVec(s.polygons[0].vertices[1], 1, 0, 0);
    EXPECT_EQ(s.prims[0].line, 7);
    EXPECT_EQ(s.prims[1].line, 9);
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].color, Vec3(1, 0, 0));
    EXPECT_EQ(s.prims[1].material, 0u);  // usemtl carries across groups
}

TEST_F(ObjLoader, LoneCarriageReturnsEndLines) {
    SceneDesc s = Load("v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r");
    ASSERT_EQ(s.prims.size(), 1u);
    EXPECT_EQ(s.prims[0].line, 4);
}

TEST_F(ObjLoader, NormalsWhenEveryVertexHasOne) {
    SceneDesc s = Load(std::string(kFourVertices) +
                       "vt 0 0\nvt 1 0\nvt 1 1\n"
                       "vn 0 0 1\nvn 0 0.6 0.8\n"
                       "f 1//1 2//2 3//1\n"
                       "f 1/1/2 2/2/2 3/3/2 4/3/1\n"
                       "f 1//1 2 3//1\n"
                       "f 1/1 2/2 3/3\n");
    ASSERT_EQ(s.polygons.size(), 4u);
    ASSERT_EQ(s.polygons[0].normals.size(), 3u);
    ExpectVec(s.polygons[0].normals[1], 0, 0.6, 0.8);
    ASSERT_EQ(s.polygons[1].normals.size(), 4u);
    ExpectVec(s.polygons[1].normals[3], 0, 0, 1);
    EXPECT_TRUE(s.polygons[2].normals.empty());
    EXPECT_TRUE(s.polygons[3].normals.empty());
}

TEST_F(ObjLoader, VerticesMayFollowTheirFaces) {
    SceneDesc s = Load("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
    ASSERT_EQ(s.polygons.size(), 1u);
    ExpectVec(s.polygons[0].vertices[1], 1, 0, 0);
}

TEST_F(ObjLoader, Materials) {
    Write("m.mtl",
          "# test materials\n"
          "newmtl shiny\n"
          "Kd 0.5 0.25 0.125\n"
          "Ks 0.3 0.6 0.9\n"
          "Ns 50\n"
          "d 0.25\n"
          "Ni 1.33\n"
          "newmtl tr\n"
          "Kd 1 1 1\n"
          "Tr 0.4\n"
          "newmtl nokd\n"
          "Ks 0.5 0.5 0.5\n");
    SceneDesc s = Load(std::string("mtllib m.mtl\n") + kFourVertices +
                       "f 1 2 3\n"  // no material yet
                       "usemtl tr\nf 1 2 3\n"
                       "usemtl shiny\nf 1 2 3 4\n"
                       "usemtl nokd\nf 1 2 3\n");
    ASSERT_EQ(s.prims.size(), 4u);
    ASSERT_EQ(s.materials.size(), 4u);  // three from the .mtl, then the default
    const Material& shiny = s.materials[s.prims[2].material];
    EXPECT_FLOAT_EQ(shiny.color.x, 0.5f);
    EXPECT_FLOAT_EQ(shiny.color.y, 0.25f);
    EXPECT_FLOAT_EQ(shiny.color.z, 0.125f);
    EXPECT_FLOAT_EQ(shiny.kd, 1.0f);
    EXPECT_FLOAT_EQ(shiny.ks, 0.6f);
    EXPECT_FLOAT_EQ(shiny.shine, 50.0f);
    EXPECT_FLOAT_EQ(shiny.transmittance, 0.75f);
    EXPECT_FLOAT_EQ(shiny.ior, 1.33f);
    const Material& tr = s.materials[s.prims[1].material];
    EXPECT_FLOAT_EQ(tr.transmittance, 0.4f);
    const Material& nokd = s.materials[s.prims[3].material];
    EXPECT_EQ(nokd.color, Vec3(1.0f));
    EXPECT_FLOAT_EQ(nokd.kd, 0.8f);
    EXPECT_FLOAT_EQ(nokd.ks, 0.5f);
    const Material& none = s.materials[s.prims[0].material];
    EXPECT_EQ(s.prims[0].material, 3u);
    EXPECT_EQ(none.color, Vec3(1.0f));
    EXPECT_FLOAT_EQ(none.kd, 0.8f);
    EXPECT_FLOAT_EQ(none.transmittance, 0.0f);
}

TEST_F(ObjLoader, UsemtlWithoutAnyLibraryKeepsTheDefault) {
    SceneDesc s = Load(std::string(kFourVertices) + "usemtl whatever\nf 1 2 3\n");
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.prims[0].material, 0u);
}

TEST_F(ObjLoader, MissingFile) {
    std::string path = (dir_ / "nope.obj").string();
    try {
        LoadObj(path);
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.Line(), 0);
        EXPECT_NE(std::string(e.what()).find("cannot open: No such file or directory"),
                  std::string::npos)
            << e.what();
    }
}

TEST_F(ObjLoader, FaceWithFewerThanThreeVertices) {
    ExpectError(std::string(kFourVertices) + "f 1 2 3\nf 1 2\n", 6, "expected at least 3");
    ExpectError(std::string(kFourVertices) + "f\n", 5, "expected at least 3");
}

TEST_F(ObjLoader, BadIndices) {
    const std::string v = kFourVertices;
    ExpectError(v + "f 1 2 5\n", 5, "only 4");
    ExpectError(v + "f 1 2 3\n\nf 0 1 2\n", 7, "index 0");
    ExpectError(v + "f -5 1 2\n", 5, "before the first vertex");
    ExpectError(v + "f 1/1 2/1 3/1\n", 5, "texture coordinate");
    ExpectError(v + "vn 0 0 1\nf 1//1 2//2 3//1\n", 6, "normal");
    ExpectError(v + "f 1 2 x\n", 5, "integer vertex index");
    ExpectError(v + "f 1/1/1/1 2 3\n", 5, "vertex reference");
    ExpectError(v + "f 1 2 3 # comment\n", 5, "'#'");
}

TEST_F(ObjLoader, NonFiniteOrShortCoordinates) {
    ExpectError("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", 2, "NaN and infinity");
    ExpectError("v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n", 3, "NaN and infinity");
    ExpectError("v 0 0 0\nv 1 0 1e39\nv 0 1 0\nf 1 2 3\n", 2, "traceable range");
    ExpectError("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", 2, "expected 3 coordinates");
    ExpectError("v 0 0 0\nv 1 0 zero\n", 2, "found 'zero'");
    ExpectError(std::string(kFourVertices) + "vn 0 nan 1\nf 1 2 3\n", 5, "normal");
}

TEST_F(ObjLoader, MaterialProblems) {
    ExpectError(std::string(kFourVertices) + "mtllib missing.mtl\nf 1 2 3\n", 5,
                "cannot open: No such file or directory");
    Write("one.mtl", "newmtl one\nKd 1 1 1\n");
    ExpectError(std::string("mtllib one.mtl\n") + kFourVertices + "usemtl two\nf 1 2 3\n", 6,
                "usemtl 'two'");
}

TEST_F(ObjLoader, NoFaces) { ExpectError(kFourVertices, 0, "no faces"); }

TEST_F(ObjLoader, NulByte) {
    ExpectError(std::string(kFourVertices) + "f 1 2 3\n" + std::string("f 1\0 2 3\n", 9), 6, "NUL");
}

TEST_F(ObjLoader, TinyobjloaderErrorsKeepTheirLine) {
    // A zero index on an `l` (polyline) statement is rejected by tinyobjloader itself.
    ExpectError(std::string(kFourVertices) + "f 1 2 3\nl 0 1\n", 6, "line 6");
}

// ---------------------------------------------------------------------------------------------
// The real OBJ files, with the counts of ../shared/scenes/real/SOURCES.md.

struct RealObj {
    const char* file;
    size_t faces;
    size_t quads;    // faces of 4 vertices; the rest are triangles
    bool normals;    // every face has vertex normals
    size_t materials;
    bool checkBox;   // no unused vertices, so the face vertices span the bbox of SOURCES.md
    DVec3 lo;
    DVec3 hi;
};

const RealObj kRealObjs[] = {
    {"bunny.obj", 69451, 0, false, 1, false, {}, {}},
    {"bunny_res2.obj", 16301, 0, false, 1, false, {}, {}},
    {"bunny_res3.obj", 3851, 0, false, 1, false, {}, {}},
    {"bunny_res4.obj", 948, 0, false, 1, true,
     {-0.0931466, 0.0336204, -0.056644}, {0.0581591, 0.181897, 0.0578008}},
    {"teapot.obj", 6320, 0, false, 1, true, {-3, 0, -2}, {3.434, 3.15, 2}},
    {"suzanne.obj", 500, 468, true, 1, true,
     {-3.86125, 0.267311, 3.25233}, {-1.12688, 2.23606, 4.95545}},
    {"spot.obj", 5856, 0, false, 1, true,
     {-0.471552, -0.736784, -0.668909}, {0.471552, 0.953646, 1.049}},
    {"dragon.obj", 47794, 0, false, 1, false, {}, {}},
    {"dragon_100k.obj", 100000, 0, false, 1, true,
     {-0.397119, -0.549512, -0.859429}, {0.377067, 0.810659, 0.912725}},
    {"armadillo.obj", 99976, 0, false, 1, true,
     {-63.4973, -54.22, -57.7145}, {63.5174, 97.087, 57.6965}},
    {"lucy.obj", 99970, 0, false, 1, true,
     {-1156.03, -605.89, -388.421}, {-225.906, 991.332, 145.348}},
    {"cornell_box.obj", 18, 18, false, 8, false, {}, {}},
    {"cornell_box_sphere.obj", 2188, 0, true, 8, true, {-1.02, 0, -1.04}, {1, 1.59, 0.99}},
    {"cornell_box_water.obj", 7088, 0, false, 9, true, {-1.02, 0, -1.04}, {1.0041, 1.59, 0.99}},
    {"sponza.obj", 66454, 0, false, 1, true,
     {-17.4028, -0.906689, -7.79851}, {17.4172, 15.6533, 7.80149}},
};

fs::path RealDir() { return fs::path(SET_SOURCE_DIR) / ".." / "shared" / "scenes" / "real"; }

TEST(ObjFiles, RealScenesMatchSources) {
    if (!fs::is_directory(RealDir())) {
        GTEST_SKIP() << "real OBJ scenes not found at " << RealDir()
                     << " (../shared is not checked out beside the project)";
    }
    for (const RealObj& r : kRealObjs) {
        SCOPED_TRACE(r.file);
        SceneDesc s;
        try {
            s = LoadScene((RealDir() / r.file).string());
        } catch (const std::exception& e) {
            ADD_FAILURE() << e.what();
            continue;
        }
        EXPECT_FALSE(s.hasView);
        EXPECT_TRUE(s.lights.empty());
        ASSERT_EQ(s.prims.size(), r.faces);
        ASSERT_EQ(s.polygons.size(), r.faces);
        EXPECT_EQ(s.materials.size(), r.materials);
        size_t quads = 0;
        size_t triangles = 0;
        size_t withNormals = 0;
        DVec3 lo(std::numeric_limits<double>::infinity());
        DVec3 hi(-std::numeric_limits<double>::infinity());
        for (size_t i = 0; i < s.prims.size(); ++i) {
            const PrimDesc& p = s.prims[i];
            ASSERT_EQ(p.index, i);
            ASSERT_LT(p.material, s.materials.size());
            const PolygonDesc& poly = s.polygons[p.index];
            ASSERT_EQ(p.kind, poly.vertices.size() == 3 ? PrimKind::kTriangle : PrimKind::kPolygon);
            quads += poly.vertices.size() == 4;
            triangles += poly.vertices.size() == 3;
            withNormals += poly.normals.size() == poly.vertices.size();
            for (const DVec3& v : poly.vertices) {
                lo = glm::min(lo, v);
                hi = glm::max(hi, v);
            }
            if (i > 0) {
                ASSERT_GT(p.line, s.prims[i - 1].line);
            }
        }
        EXPECT_EQ(quads, r.quads);
        EXPECT_EQ(triangles, r.faces - r.quads);
        if (r.normals) {
            EXPECT_EQ(withNormals, r.faces);
        }
        if (r.checkBox) {
            // SOURCES.md prints six significant digits.
            double tol = 1e-5 * (1.0 + glm::length(r.hi - r.lo));
            for (int a = 0; a < 3; ++a) {
                EXPECT_NEAR(lo[a], r.lo[a], tol) << "axis " << a;
                EXPECT_NEAR(hi[a], r.hi[a], tol) << "axis " << a;
            }
        }
    }
}

TEST(ObjFiles, CornellBoxMaterialsAndRelativeIndices) {
    fs::path file = RealDir() / "cornell_box.obj";
    if (!fs::exists(file)) {
        GTEST_SKIP() << "cornell_box.obj not found in " << RealDir();
    }
    SceneDesc s = LoadObj(file.string());
    ASSERT_EQ(s.prims.size(), 18u);
    // Line 62 is the leftWall face ("usemtl leftWall" at line 61; Kd 0.63 0.065 0.05).
    bool found = false;
    for (const PrimDesc& p : s.prims) {
        EXPECT_EQ(p.kind, PrimKind::kPolygon);
        if (p.line == 62) {
            found = true;
            const Material& m = s.materials[p.material];
            EXPECT_FLOAT_EQ(m.color.x, 0.63f);
            EXPECT_FLOAT_EQ(m.color.y, 0.065f);
            EXPECT_FLOAT_EQ(m.color.z, 0.05f);
            EXPECT_FLOAT_EQ(m.shine, 10.0f);
            EXPECT_FLOAT_EQ(m.ks, 0.0f);
        }
    }
    EXPECT_TRUE(found) << "no face at line 62";
}

TEST(ObjFiles, EveryRealObjLoads) {
    if (!fs::is_directory(RealDir())) {
        GTEST_SKIP() << "real OBJ scenes not found at " << RealDir();
    }
    size_t n = 0;
    for (const auto& entry : fs::directory_iterator(RealDir())) {
        if (entry.path().extension() != ".obj") {
            continue;
        }
        ++n;
        SCOPED_TRACE(entry.path().string());
        EXPECT_NO_THROW(LoadScene(entry.path().string()));
    }
    EXPECT_EQ(n, sizeof kRealObjs / sizeof kRealObjs[0]) << "a file is not in kRealObjs";
}

}  // namespace
}  // namespace setmpi
