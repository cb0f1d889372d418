// Tests of src/common/scene/nff_parser.cpp and the NFF side of scene/loaders.cpp: every entity of NFF.TXT,
// the token-based reading (cones on one line or three, view keywords on any lines), every kind
// of malformed input with the line it must name, and every SPD scene we have.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/util/errors.h"
#include "common/scene/loaders.h"

namespace setmpi {
namespace {

namespace fs = std::filesystem;

// A complete view, 7 lines; the tests below append their entities after it, from line 8.
const std::string kView =
    "v\n"
    "from 1 2 10\n"
    "at 0 0 0\n"
    "up 0 1 0\n"
    "angle 40\n"
    "hither 0.5\n"
    "resolution 64 48\n";

SceneDesc Parse(const std::string& text) { return ParseNff(text, "test.nff"); }

// Parsing `text` must throw InputError at `line`, with `fragment` in the one-line message.
void ExpectError(const std::string& text, int line, const std::string& fragment = "") {
    SCOPED_TRACE(text.substr(0, 200));
    try {
        Parse(text);
        ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find("test.nff:" + std::to_string(line) + ":"), std::string::npos)
            << what;
        EXPECT_EQ(e.Line(), line) << what;
        EXPECT_EQ(e.File(), "test.nff");
        EXPECT_EQ(what.find('\n'), std::string::npos) << "message is not one line: " << what;
        if (!fragment.empty()) {
            EXPECT_NE(what.find(fragment), std::string::npos) << what;
        }
    }
}

void ExpectVec(const DVec3& v, double x, double y, double z) {
    EXPECT_DOUBLE_EQ(v.x, x);
    EXPECT_DOUBLE_EQ(v.y, y);
    EXPECT_DOUBLE_EQ(v.z, z);
}

// ---------------------------------------------------------------------------------------------
// Entities

TEST(NffParser, View) {
    SceneDesc s = Parse(kView);
    EXPECT_TRUE(s.hasView);
    ExpectVec(s.camera.from, 1, 2, 10);
    ExpectVec(s.camera.at, 0, 0, 0);
    ExpectVec(s.camera.up, 0, 1, 0);
    EXPECT_DOUBLE_EQ(s.camera.angleDeg, 40);
    EXPECT_DOUBLE_EQ(s.camera.hither, 0.5);
    EXPECT_EQ(s.camera.width, 64);
    EXPECT_EQ(s.camera.height, 48);
    EXPECT_EQ(s.path, "test.nff");
    EXPECT_TRUE(s.prims.empty());
    EXPECT_TRUE(s.materials.empty());
}

TEST(NffParser, ViewKeywordsOnAnyLines) {
    SceneDesc one = Parse("v from 1 2 10 at 0 0 0 up 0 1 0 angle 40 hither 0.5 resolution 64 48");
    SceneDesc split = Parse("v\nfrom\n1\n2\n10\nat 0\n0 0 up 0 1\n0\nangle\n40 hither 0.5\n"
                            "resolution 64\n48\n");
    for (const SceneDesc* s : {&one, &split}) {
        ExpectVec(s->camera.from, 1, 2, 10);
        ExpectVec(s->camera.up, 0, 1, 0);
        EXPECT_DOUBLE_EQ(s->camera.angleDeg, 40);
        EXPECT_EQ(s->camera.width, 64);
        EXPECT_EQ(s->camera.height, 48);
    }
}

TEST(NffParser, ViewWithoutHitherKeepsZero) {
    SceneDesc s = Parse("v\nfrom 0 0 1\nat 0 0 0\nup 0 1 0\nangle 30\nresolution 8 8\n");
    EXPECT_DOUBLE_EQ(s.camera.hither, 0.0);
}

TEST(NffParser, Background) {
    SceneDesc s = Parse(kView + "b 0.1 0.2 0.3\n");
    EXPECT_FLOAT_EQ(s.background.x, 0.1f);
    EXPECT_FLOAT_EQ(s.background.y, 0.2f);
    EXPECT_FLOAT_EQ(s.background.z, 0.3f);
}

TEST(NffParser, BackgroundDefaultsToBlack) {
    SceneDesc s = Parse(kView);
    EXPECT_EQ(s.background, Vec3(0.0f));
}

TEST(NffParser, LightWithoutColour) {
    SceneDesc s = Parse(kView + "l 1 2 3\n");
    ASSERT_EQ(s.lights.size(), 1u);
    ExpectVec(s.lights[0].position, 1, 2, 3);
    EXPECT_FALSE(s.lights[0].hasColor);
}

TEST(NffParser, LightWithColour) {
    SceneDesc s = Parse(kView + "l 1 2 3 0.5 0.25 1\n");
    ASSERT_EQ(s.lights.size(), 1u);
    ExpectVec(s.lights[0].position, 1, 2, 3);
    EXPECT_TRUE(s.lights[0].hasColor);
    EXPECT_FLOAT_EQ(s.lights[0].color.x, 0.5f);
    EXPECT_FLOAT_EQ(s.lights[0].color.y, 0.25f);
    EXPECT_FLOAT_EQ(s.lights[0].color.z, 1.0f);
}

TEST(NffParser, LightColourIsReadOnlyWhenANumberFollows) {
    // The colour may also be on the next line; a keyword after x y z means there is none.
    SceneDesc s = Parse(kView + "l 1 2 3\nl 4 5 6\n0.1 0.2 0.3\nl 7 8 9\ns 0 0 0 1\nl 1 1 1");
    ASSERT_EQ(s.lights.size(), 4u);
    EXPECT_FALSE(s.lights[0].hasColor);
    EXPECT_TRUE(s.lights[1].hasColor);
    EXPECT_FLOAT_EQ(s.lights[1].color.z, 0.3f);
    EXPECT_FALSE(s.lights[2].hasColor);
    ExpectVec(s.lights[2].position, 7, 8, 9);
    EXPECT_FALSE(s.lights[3].hasColor);
    EXPECT_EQ(s.spheres.size(), 1u);
}

TEST(NffParser, Material) {
    SceneDesc s = Parse(kView + "f 0.1 0.2 0.3 0.7 0.3 50 0.4 1.5\ns 0 0 0 1\n");
    ASSERT_EQ(s.materials.size(), 1u);
    const Material& m = s.materials[0];
    EXPECT_FLOAT_EQ(m.color.x, 0.1f);
    EXPECT_FLOAT_EQ(m.color.y, 0.2f);
    EXPECT_FLOAT_EQ(m.color.z, 0.3f);
    EXPECT_FLOAT_EQ(m.kd, 0.7f);
    EXPECT_FLOAT_EQ(m.ks, 0.3f);
    EXPECT_FLOAT_EQ(m.shine, 50.0f);
    EXPECT_FLOAT_EQ(m.transmittance, 0.4f);
    EXPECT_FLOAT_EQ(m.ior, 1.5f);
    EXPECT_EQ(s.prims[0].material, 0u);
}

TEST(NffParser, MaterialIndicesFollowTheFile) {
    // A primitive before any `f` gets a default material; each `f` appends one.
    SceneDesc s = Parse(kView +
                        "s 0 0 0 1\n"
                        "f 1 0 0 1 0 1 0 1\n"
                        "s 1 0 0 1\n"
                        "s 2 0 0 1\n"
                        "f 0 1 0 1 0 1 0 1\n"
                        "f 0 0 1 1 0 1 0 1\n"
                        "s 3 0 0 1\n");
    ASSERT_EQ(s.materials.size(), 4u);
    EXPECT_EQ(s.materials[0].color, Vec3(1.0f));  // the default
    EXPECT_EQ(s.materials[1].color, Vec3(1, 0, 0));
    EXPECT_EQ(s.materials[3].color, Vec3(0, 0, 1));
    ASSERT_EQ(s.prims.size(), 4u);
    EXPECT_EQ(s.prims[0].material, 0u);
    EXPECT_EQ(s.prims[1].material, 1u);
    EXPECT_EQ(s.prims[2].material, 1u);
    EXPECT_EQ(s.prims[3].material, 3u);
}

TEST(NffParser, Sphere) {
    SceneDesc s = Parse(kView + "s 1.5 -2 3e2 0.25\n");
    ASSERT_EQ(s.spheres.size(), 1u);
    ExpectVec(s.spheres[0].center, 1.5, -2, 300);
    EXPECT_DOUBLE_EQ(s.spheres[0].radius, 0.25);
    ASSERT_EQ(s.prims.size(), 1u);
    EXPECT_EQ(s.prims[0].kind, PrimKind::kSphere);
    EXPECT_EQ(s.prims[0].index, 0u);
    EXPECT_EQ(s.prims[0].line, 8);
}

TEST(NffParser, NegativeSphereRadiusIsLegal) {
    SceneDesc s = Parse(kView + "s 0 0 0 -2\n");
    EXPECT_DOUBLE_EQ(s.spheres[0].radius, -2);
}

TEST(NffParser, ConeOnOneLineAndOnThreeLinesAgree) {
    // The SPD generators write both records on the `c` line, NFF.TXT on the next two lines.
    SceneDesc a = Parse(kView + "c 0 0 1 0.5 1 2 3 0.25\n");
    SceneDesc b = Parse(kView + "c\n0 0 1 0.5\n1 2 3 0.25\n");
    for (const SceneDesc* s : {&a, &b}) {
        ASSERT_EQ(s->cones.size(), 1u);
        const ConeDesc& c = s->cones[0];
        ExpectVec(c.base, 0, 0, 1);
        EXPECT_DOUBLE_EQ(c.baseRadius, 0.5);
        ExpectVec(c.apex, 1, 2, 3);
        EXPECT_DOUBLE_EQ(c.apexRadius, 0.25);
        ASSERT_EQ(s->prims.size(), 1u);
        EXPECT_EQ(s->prims[0].kind, PrimKind::kCone);
        EXPECT_EQ(s->prims[0].line, 8);
    }
}

TEST(NffParser, ConeMayComeToAPointOrBeInsideOut) {
    SceneDesc s = Parse(kView + "c 0 0 0 1 0 0 1 0\nc 0 0 0 0 0 0 1 1\nc 0 0 0 -1 0 0 1 -0.5\n");
    ASSERT_EQ(s.cones.size(), 3u);
    EXPECT_DOUBLE_EQ(s.cones[0].apexRadius, 0.0);
    EXPECT_DOUBLE_EQ(s.cones[1].baseRadius, 0.0);
    EXPECT_DOUBLE_EQ(s.cones[2].baseRadius, -1.0);
}

TEST(NffParser, Triangle) {
    SceneDesc s = Parse(kView + "p 3\n0 0 0\n1 0 0\n0 1 0\n");
    ASSERT_EQ(s.polygons.size(), 1u);
    ASSERT_EQ(s.polygons[0].vertices.size(), 3u);
    ExpectVec(s.polygons[0].vertices[1], 1, 0, 0);
    ExpectVec(s.polygons[0].vertices[2], 0, 1, 0);
    EXPECT_TRUE(s.polygons[0].normals.empty());
    EXPECT_EQ(s.prims[0].kind, PrimKind::kTriangle);
    EXPECT_EQ(s.prims[0].line, 8);
}

TEST(NffParser, PolygonOfManyVertices) {
    // gears has 144-vertex polygons.
    std::ostringstream text;
    text << kView << "p 144\n";
    for (int i = 0; i < 144; ++i) {
        text << i << " " << -i << " 0.5\n";
    }
    SceneDesc s = Parse(text.str());
    ASSERT_EQ(s.polygons.size(), 1u);
    ASSERT_EQ(s.polygons[0].vertices.size(), 144u);
    ExpectVec(s.polygons[0].vertices[143], 143, -143, 0.5);
    EXPECT_EQ(s.prims[0].kind, PrimKind::kPolygon);
}

TEST(NffParser, QuadIsOnePolygon) {
    SceneDesc s = Parse(kView + "p 4 0 0 0 1 0 0 1 1 0 0 1 0\n");
    ASSERT_EQ(s.prims.size(), 1u);
    EXPECT_EQ(s.prims[0].kind, PrimKind::kPolygon);
    EXPECT_EQ(s.polygons[0].vertices.size(), 4u);
}

TEST(NffParser, PolygonalPatch) {
    SceneDesc s = Parse(kView +
                        "pp 3\n"
                        "0 0 0 0 0 1\n"
                        "1 0 0 0 0.6 0.8\n"
                        "0 1 0 0.6 0 0.8\n"
                        "pp 4\n"
                        "0 0 0 0 0 1  1 0 0 0 0 1  1 1 0 0 0 1  0 1 0 0 0 1\n");
    ASSERT_EQ(s.polygons.size(), 2u);
    const PolygonDesc& p = s.polygons[0];
    ASSERT_EQ(p.vertices.size(), 3u);
    ASSERT_EQ(p.normals.size(), 3u);
    ExpectVec(p.vertices[1], 1, 0, 0);
    ExpectVec(p.normals[1], 0, 0.6, 0.8);
    ExpectVec(p.normals[2], 0.6, 0, 0.8);
    EXPECT_EQ(s.prims[0].kind, PrimKind::kTriangle);
    EXPECT_EQ(s.prims[1].kind, PrimKind::kPolygon);
    EXPECT_EQ(s.polygons[1].normals.size(), 4u);
    EXPECT_EQ(s.prims[1].line, 12);
}

TEST(NffParser, ZeroAreaPolygonIsNotAnError) {
    // BuildScene leaves these out with a warning; the parser keeps them and their ids.
    SceneDesc s = Parse(kView + "p 3 0 0 0 1 1 1 2 2 2\np 3 0 0 0 0 0 0 0 0 0\n");
    EXPECT_EQ(s.polygons.size(), 2u);
    EXPECT_EQ(s.prims.size(), 2u);
}

TEST(NffParser, PrimitiveIdsInFileOrder) {
    SceneDesc s = Parse(kView +
                        "s 0 0 0 1\n"            // 8: prim 0
                        "p 3 0 0 0 1 0 0 0 1 0\n"  // 9: prim 1
                        "c 0 0 0 1 0 0 1 1\n"    // 10: prim 2
                        "s 1 1 1 1\n"            // 11: prim 3
                        "pp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0 1\n"  // 12: prim 4
                        "p 4 0 0 0 1 0 0 1 1 0 0 1 0\n");           // 13: prim 5
    ASSERT_EQ(s.prims.size(), 6u);
    const PrimKind kinds[] = {PrimKind::kSphere,  PrimKind::kTriangle, PrimKind::kCone,
                              PrimKind::kSphere,  PrimKind::kTriangle, PrimKind::kPolygon};
    const uint32_t indices[] = {0, 0, 0, 1, 1, 2};
    for (int i = 0; i < 6; ++i) {
        EXPECT_EQ(s.prims[i].kind, kinds[i]) << i;
        EXPECT_EQ(s.prims[i].index, indices[i]) << i;
        EXPECT_EQ(s.prims[i].line, 8 + i) << i;
    }
    ExpectVec(s.spheres[1].center, 1, 1, 1);
}

TEST(NffParser, CommentsAnywhere) {
    SceneDesc s = Parse(
        "# leading comment\n"
        "v # after v\n"
        "from 1 2 10 # after from\n"
        "#at 5 5 5\n"
        "at 0 0 0\n"
        "up 0 1 0#glued to a number\n"
        "angle 40\n"
        "hither 0.5\n"
        "resolution 64 48\n"
        "# a comment with UTF-8: caf\xC3\xA9 \xE2\x82\xAC\n"
        "s 0 0 0 1 # s 9 9 9 9\n"
        "p 3 # count\n"
        "0 0 0 # first\n"
        "1 0 0\n"
        "#\n"
        "0 1 0\n"
        "#");
    ExpectVec(s.camera.at, 0, 0, 0);
    ExpectVec(s.camera.up, 0, 1, 0);
    EXPECT_EQ(s.spheres.size(), 1u);
    ASSERT_EQ(s.polygons.size(), 1u);
    ExpectVec(s.polygons[0].vertices[2], 0, 1, 0);
    EXPECT_EQ(s.prims[0].line, 11);
    EXPECT_EQ(s.prims[1].line, 12);
}

TEST(NffParser, CrlfTabsAndByteOrderMark) {
    SceneDesc s = Parse("\xEF\xBB\xBFv\r\nfrom 1 2 10\r\nat\t0 0 0\r\nup 0 1 0\r\nangle 40\r\n"
                        "hither 0.5\r\nresolution 64 48\r\ns\t1 2 3\t4\r\n");
    ASSERT_EQ(s.spheres.size(), 1u);
    EXPECT_DOUBLE_EQ(s.spheres[0].radius, 4);
    EXPECT_EQ(s.prims[0].line, 8);
}

TEST(NffParser, NumberForms) {
    SceneDesc s = Parse(kView + "s +1 -.5 1E+2 2.5e-1\ns 1e-400 0 0 1\n");
    ExpectVec(s.spheres[0].center, 1, -0.5, 100);
    EXPECT_DOUBLE_EQ(s.spheres[0].radius, 0.25);
    EXPECT_DOUBLE_EQ(s.spheres[1].center.x, 0.0);  // underflow rounds to zero
}

TEST(NffParser, ViewMayFollowPrimitives) {
    // NFF.TXT asks for the view first; nothing here depends on it.
    SceneDesc s = Parse("s 0 0 0 1\n" + kView);
    EXPECT_TRUE(s.hasView);
    EXPECT_EQ(s.spheres.size(), 1u);
}

// ---------------------------------------------------------------------------------------------
// Malformed input: each names the line of the problem.

TEST(NffParserErrors, EmptyFile) {
    ExpectError("", 1, "empty");
    ExpectError("  \n\n\t\n", 1, "empty");
    ExpectError("# only\n# comments\n", 1, "empty");
}

TEST(NffParserErrors, MissingView) {
    ExpectError("b 0 0 0\nl 1 1 1\n\ns 0 0 0 1\ns 1 1 1 1\n", 4, "no view");
    ExpectError("b 0 0 0\nl 1 1 1\n", 1, "no view");
}

TEST(NffParserErrors, SecondView) { ExpectError(kView + "s 0 0 0 1\n" + kView, 9, "second view"); }

TEST(NffParserErrors, ViewKeywordMissingOrRepeated) {
    ExpectError("v\nfrom 0 0 1\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\ns 0 0 0 1\n", 1,
                "'resolution'");
    ExpectError("v\nfrom 0 0 1\nat 0 0 0\nup 0 1 0\nangel 45\n", 5, "'angle'");
    ExpectError("v\nfrom 0 0 1\nat 0 0 0\nat 0 0 0\n", 4, "twice");
    ExpectError("v\nfrom 0 0 1\nat 0 0", 3, "'at'");
}

TEST(NffParserErrors, DegenerateView) {
    ExpectError("v\nfrom 0 0 0\nat 0 0 0\nup 0 1 0\nangle 45\nresolution 8 8\n", 3, "coincide");
    ExpectError("v\nfrom 0 0 1\nat 0 0 0\nup 0 0 2\nangle 45\nresolution 8 8\n", 4, "parallel");
}

TEST(NffParserErrors, Resolution) {
    const std::string head = "v\nfrom 0 0 1\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\n";
    ExpectError(head + "resolution 0 512\n", 7, "positive integer");
    ExpectError(head + "resolution 512 -5\n", 7, "positive integer");
    ExpectError(head + "resolution 512\n12.5\n", 8, "positive integer");
    ExpectError(head + "resolution 512 abc\n", 7, "positive integer");
    ExpectError(head + "resolution 99999999999999999999 512\n", 7, "positive integer");
    ExpectError(head + "resolution 512\n", 7, "end of file");
}

TEST(NffParserErrors, Angle) {
    const std::string head = "v\nfrom 0 0 1\nat 0 0 0\nup 0 1 0\n";
    for (const char* angle : {"0", "180", "-10", "200", "1e300"}) {
        ExpectError(head + "hither 1\nangle\n" + angle + "\nresolution 8 8\n", 7, "angle");
    }
}

TEST(NffParserErrors, TruncatedPolygon) {
    ExpectError(kView + "s 0 0 0 1\np 4\n0.5 0.5 0.5\n0.25 0.5 0.5\n0.5 0.25 0.5\n", 9,
                "expected 3 more vertex coordinates of polygon started at line 9, found end of "
                "file");
    ExpectError(kView + "p 4\n0.5 0.5 0.5\n0.25 0.5 0.5\n0.5 0.25 0.5\n0.5\n", 8,
                "expected 2 more vertex coordinates");
    ExpectError(kView + "p", 8, "vertex count");
}

TEST(NffParserErrors, TruncatedPolygonFollowedByNextEntity) {
    // The polygon is short; the `s` after it is fine, so the polygon's line is named.
    ExpectError(kView + "p 4\n0.5 0.5 0.5\n0.25 0.5 0.5\n0.5 0.25 0.5\ns 0 0 0 1\n", 8,
                "found the next entity 's' at line 12");
}

TEST(NffParserErrors, TruncatedPatch) {
    ExpectError(kView + "pp 3\n0.5 0.5 0.5 0 0 1\n0.25 0.5 0.5 0 0 1\n0.5 0.25 0.5 0 0\n", 8,
                "expected 1 more vertex and normal coordinate of patch started at line 8");
}

TEST(NffParserErrors, TruncatedEntities) {
    ExpectError(kView + "s 0 0 0", 8, "sphere");
    ExpectError(kView + "s 0 0 0\ns 1 1 1 1\n", 8, "1 more number of sphere");
    ExpectError(kView + "c\n0 0 0 1\n0 0 1", 8, "cone");
    ExpectError(kView + "f 1 1 1 1 0 1 0", 8, "fill material");
    ExpectError(kView + "l 1 2", 8, "light");
    ExpectError(kView + "l 1 2 3 0.5 0.5", 8, "light colour");
    ExpectError(kView + "b 0 0", 8, "background");
    ExpectError("v\nfrom 1 2\nat 0 0 0\n", 2, "'from'");
}

TEST(NffParserErrors, NotANumber) {
    ExpectError(kView + "s 0 0 0 1\ns 0 x 0 1\n", 9, "found 'x'");
    ExpectError(kView + "p 3\n0 0 0\n1 0 0\n0 1 zero\n", 11, "found 'zero'");
    ExpectError(kView + "s 0 0 0 0x10\n", 8, "found '0x10'");
}

TEST(NffParserErrors, NanAndInfinity) {
    for (const char* bad : {"nan", "NaN", "-nan", "inf", "-inf", "infinity", "+inf"}) {
        ExpectError(kView + "\ns 0 " + bad + " 0 1\n", 9, "NaN and infinity");
        ExpectError(kView + "p 3\n0 0 0\n1 0 0\n0 1 " + bad + "\n", 11, "NaN and infinity");
    }
    ExpectError(kView + "l 1 2 3 nan 1 1\n", 8, "NaN and infinity");
    ExpectError(kView + "l 1 2 3\nnan 1 1\n", 9, "NaN and infinity");
    ExpectError(kView + "f 1 1 1 1 0 inf 0 1\n", 8, "NaN and infinity");
    ExpectError("v\nfrom 0 0 1\nat 0 0 nan\n", 3, "NaN and infinity");
}

TEST(NffParserErrors, Overflow) {
    ExpectError(kView + "s 0 0 1e999 1\n", 8, "overflows");
    ExpectError(kView + "s 0 0 0 -1e400\n", 8, "overflows");
    ExpectError(kView + "s 0 0 10000e305 1\n", 8, "overflows");
    ExpectError(kView + "s 0 0 0.0001e313 1\n", 8, "overflows");
    ExpectError(kView + "s 0 0 " + std::string(400, '9') + " 1\n", 8, "overflows");
}

TEST(NffParser, LargeButFiniteAndUnderflowingNumbers) {
    SceneDesc s = Parse(kView + "s 1000e305 0.001e311 -1e-400 1\ns 0.00001e-320 0 0 1\n");
    EXPECT_DOUBLE_EQ(s.spheres[0].center.x, 1e308);
    EXPECT_DOUBLE_EQ(s.spheres[0].center.y, 1e308);
    EXPECT_EQ(s.spheres[0].center.z, 0.0);
    EXPECT_EQ(s.spheres[1].center.x, 0.0);
}

TEST(NffParserErrors, TooFewPolygonVertices) {
    ExpectError(kView + "p 2\n0 0 0\n1 0 0\n", 8, "at least 3");
    ExpectError(kView + "p 0\n", 8, "at least 3");
    ExpectError(kView + "s 0 0 0 1\npp -1\n", 9, "at least 3");
}

TEST(NffParserErrors, BadVertexCount) {
    ExpectError(kView + "p 3.0\n0 0 0\n1 0 0\n0 1 0\n", 8, "integer vertex count");
    ExpectError(kView + "p three\n", 8, "integer vertex count");
    ExpectError(kView + "p s 0 0 0 1\n", 8, "vertex count");
}

TEST(NffParserErrors, AbsurdVertexCount) {
    ExpectError(kView + "p 2000000\n0 0 0\n", 8, "limit");
    ExpectError(kView + "p 99999999999999999999999\n", 8, "integer vertex count");
    ExpectError(kView + "\npp 500000\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n", 9,
                "at most");
    ExpectError(kView + "p 1000\n0.5 0.5 0.5\n", 8, "at most");
}

TEST(NffParserErrors, ZeroRadiusSphere) {
    ExpectError(kView + "s 0 0 0 1\ns 1 2 3 0\n", 9, "radius zero");
    ExpectError(kView + "s 1 2 3 -0.0\n", 8, "radius zero");
}

TEST(NffParserErrors, ConeWithBothRadiiZero) {
    ExpectError(kView + "c 0 0 0 0 0 0 1 0\n", 8, "both radii zero");
    ExpectError(kView + "s 0 0 0 1\nc\n0 0 0 0\n0 0 1 0\n", 9, "both radii zero");
}

TEST(NffParserErrors, ConeBaseAndApexCoincide) {
    ExpectError(kView + "c 1 2 3 1 1 2 3 0.5\n", 8, "coincide");
}

TEST(NffParserErrors, UnknownEntity) {
    ExpectError(kView + "s 0 0 0 1\nsphere 0 0 0 1\n", 9, "unknown entity 'sphere'");
    ExpectError(kView + "S 0 0 0 1\n", 8, "unknown entity");
    ExpectError(kView + "s 0 0 0 1\nfrom 0 0 0\n", 9, "unknown entity 'from'");
    ExpectError(kView + "from 0 0 0\n", 8, "given twice");
    ExpectError(kView + "s 0 0 0 1 5\n", 8, "number '5'");
    ExpectError(kView + "\x01\x02\n", 8, "unknown entity '?" "?'");
}

TEST(NffParserErrors, InvalidUtf8) {
    ExpectError(kView + "# caf\xE9\n", 8, "UTF-8");          // Latin-1 byte
    ExpectError("# ok\n# ok\n\xFF\n", 3, "0xFF");
    ExpectError(kView + "\n\n# \xC0\xAF overlong\n", 10, "UTF-8");
    ExpectError(kView + "# \xED\xA0\x80 surrogate\n", 8, "UTF-8");
    ExpectError(kView + "# \xF4\x90\x80\x80 above U+10FFFF\n", 8, "UTF-8");
    ExpectError(kView + "# truncated \xE2\x82", 8, "UTF-8");
    ExpectError(kView + "# split \xE2\n\x82\xAC\n", 8, "UTF-8");
}

TEST(NffParserErrors, LongTokensAreCutInMessages) {
    std::string longWord(5000, 'x');
    try {
        Parse(kView + longWord + "\n");
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        EXPECT_LT(std::string(e.what()).size(), 200u) << e.what();
    }
}

// Random damage to a valid scene must give a scene or an InputError, never anything else. The
// fuzzer (tests/fuzz) does this for real; this is a quick deterministic guard in every test run.
TEST(NffParserErrors, MutatedInputNeverEscapesAsAnotherError) {
    const std::string base = kView +
                             "b 0.1 0.2 0.3\nl 1 2 3\nl 1 2 3 1 1 1\nf 1 0 0 1 0 1 0 1\n"
                             "s 0 0 0 1\nc 0 0 0 1 0 0 1 0.5\np 3 0 0 0 1 0 0 0 1 0\n"
                             "pp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n";
    const char alphabet[] = "0123456789 .-+e\n#pscflbv\xC3\xA9\xFFnai";
    std::mt19937 rng(12345);
    int parsed = 0;
    for (int iter = 0; iter < 3000; ++iter) {
        std::string text = base;
        int edits = 1 + static_cast<int>(rng() % 4);
        for (int k = 0; k < edits; ++k) {
            size_t at = rng() % (text.size() + 1);
            char c = alphabet[rng() % (sizeof alphabet - 1)];
            switch (rng() % 3) {
                case 0:
                    text.insert(at, 1, c);
                    break;
                case 1:
                    if (at < text.size()) text.erase(at, 1 + rng() % 8);
                    break;
                default:
                    if (at < text.size()) text[at] = c;
                    break;
            }
        }
        try {
            Parse(text);
            ++parsed;
        } catch (const InputError& e) {
            EXPECT_GE(e.Line(), 1);
        }
    }
    EXPECT_GT(parsed, 0);
}

// ---------------------------------------------------------------------------------------------
// Real files

// Primitive counts by a plain line scan, independent of the parser: in the SPD files every
// entity keyword starts its line.
struct LineCounts {
    size_t spheres = 0, cones = 0, polygons = 0, triangles = 0, materials = 0, lights = 0;
};

LineCounts CountByLines(const fs::path& file) {
    std::ifstream in(file);
    LineCounts n;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string key;
        words >> key;
        if (key == "s") {
            ++n.spheres;
        } else if (key == "c") {
            ++n.cones;
        } else if (key == "p" || key == "pp") {
            ++n.polygons;
            int count = 0;
            words >> count;
            n.triangles += count == 3;
        } else if (key == "f") {
            ++n.materials;
        } else if (key == "l") {
            ++n.lights;
        }
    }
    return n;
}

void CheckSceneAgainstLineCounts(const fs::path& file) {
    SCOPED_TRACE(file.string());
    SceneDesc s;
    try {
        s = LoadScene(file.string());
    } catch (const std::exception& e) {
        FAIL() << e.what();
    }
    LineCounts n = CountByLines(file);
    EXPECT_TRUE(s.hasView);
    EXPECT_EQ(s.spheres.size(), n.spheres);
    EXPECT_EQ(s.cones.size(), n.cones);
    EXPECT_EQ(s.polygons.size(), n.polygons);
    EXPECT_EQ(s.prims.size(), n.spheres + n.cones + n.polygons);
    EXPECT_EQ(s.lights.size(), n.lights);
    EXPECT_GE(s.materials.size(), n.materials);
    EXPECT_LE(s.materials.size(), n.materials + 1);
    size_t triangles = 0;
    for (size_t i = 0; i < s.prims.size(); ++i) {
        const PrimDesc& p = s.prims[i];
        triangles += p.kind == PrimKind::kTriangle;
        ASSERT_LT(p.material, s.materials.size());
        ASSERT_GT(p.line, 0);
        if (i > 0) {
            ASSERT_GT(p.line, s.prims[i - 1].line);
        }
    }
    EXPECT_EQ(triangles, n.triangles);
}

std::vector<fs::path> FilesIn(const fs::path& dir, const std::string& ext) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.path().extension() == ext) {
            files.push_back(entry.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

TEST(NffFiles, VendoredScenesLoadWithTheRightCounts) {
    const fs::path dir = fs::path(SET_SOURCE_DIR) / "tests" / "data";
    std::vector<fs::path> files = FilesIn(dir, ".nff");
    ASSERT_GE(files.size(), 14u) << "expected tests/data/*_1.nff and *_2.nff in " << dir;
    for (const fs::path& f : files) {
        CheckSceneAgainstLineCounts(f);
    }
}

TEST(NffFiles, VendoredSceneDetails) {
    const fs::path dir = fs::path(SET_SOURCE_DIR) / "tests" / "data";
    // tree_1: cones on the `c` line; the first one from its line 23.
    SceneDesc tree = LoadNff((dir / "tree_1.nff").string());
    ASSERT_EQ(tree.cones.size(), 3u);
    ExpectVec(tree.cones[0].base, 0, 0, 0);
    EXPECT_DOUBLE_EQ(tree.cones[0].baseRadius, 0.15);
    ExpectVec(tree.cones[0].apex, 0, 0, 1);
    EXPECT_DOUBLE_EQ(tree.cones[0].apexRadius, 0.1005);
    ExpectVec(tree.camera.from, 4.5, 0.4, 2);
    EXPECT_EQ(tree.lights.size(), 7u);
    EXPECT_FLOAT_EQ(tree.background.z, 0.753f);
    // teapot_1: patches carry a normal per vertex.
    SceneDesc teapot = LoadNff((dir / "teapot_1.nff").string());
    for (size_t i = 0; i < teapot.prims.size(); ++i) {
        const PolygonDesc& p = teapot.polygons[teapot.prims[i].index];
        if (teapot.prims[i].kind == PrimKind::kTriangle) {
            EXPECT_EQ(p.normals.size(), 3u);
        }
    }
    // gears_1: polygons of many vertices.
    SceneDesc gears = LoadNff((dir / "gears_1.nff").string());
    size_t most = 0;
    for (const PolygonDesc& p : gears.polygons) {
        most = std::max(most, p.vertices.size());
    }
    EXPECT_GE(most, 24u);
}

TEST(NffFiles, AllSpdScenesLoad) {
    const fs::path dir = fs::path(SET_SOURCE_DIR) / ".." / "shared" / "scenes" / "spd";
    if (!fs::is_directory(dir)) {
        GTEST_SKIP() << "SPD scenes not found at " << dir
                     << " (../shared is not checked out beside the project)";
    }
    std::vector<fs::path> files = FilesIn(dir, ".nff");
    ASSERT_FALSE(files.empty());
    for (const fs::path& f : files) {
        CheckSceneAgainstLineCounts(f);
    }
}

TEST(NffFiles, BigSpdScenesHaveTheKnownCounts) {
    const fs::path dir = fs::path(SET_SOURCE_DIR) / ".." / "shared" / "scenes" / "spd";
    if (!fs::exists(dir / "balls_5.nff") || !fs::exists(dir / "mount_8.nff")) {
        GTEST_SKIP() << "balls_5.nff / mount_8.nff not found in " << dir;
    }
    SceneDesc balls = LoadNff((dir / "balls_5.nff").string());
    EXPECT_EQ(balls.spheres.size(), 66430u);
    SceneDesc mount = LoadNff((dir / "mount_8.nff").string());
    EXPECT_EQ(mount.polygons.size(), 131072u);
    EXPECT_EQ(mount.spheres.size(), 4u);
    SceneDesc gears = LoadNff((dir / "gears_1.nff").string());
    size_t most = 0;
    for (const PolygonDesc& p : gears.polygons) {
        most = std::max(most, p.vertices.size());
    }
    EXPECT_EQ(most, 144u);
}

// ---------------------------------------------------------------------------------------------
// LoadScene / LoadNff

class NffLoadScene : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() / (std::string("set_nff_test_") + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string Write(const std::string& name, const std::string& text) {
        fs::path p = dir_ / name;
        std::ofstream(p, std::ios::binary) << text;
        return p.string();
    }

    fs::path dir_;
};

TEST_F(NffLoadScene, DispatchesOnExtensionCaseInsensitively) {
    std::string nff = Write("scene.NFF", kView + "s 0 0 0 1\n");
    SceneDesc s = LoadScene(nff);
    EXPECT_EQ(s.spheres.size(), 1u);
    EXPECT_EQ(s.path, nff);
    std::string obj = Write("mesh.Obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    SceneDesc o = LoadScene(obj);
    EXPECT_EQ(o.polygons.size(), 1u);
    EXPECT_FALSE(o.hasView);
}

TEST_F(NffLoadScene, UnknownExtension) {
    for (const char* name : {"scene.ply", "scene", "dir.nff/scene"}) {
        std::string path = (dir_ / name).string();
        try {
            LoadScene(path);
            ADD_FAILURE() << "no InputError for " << path;
        } catch (const InputError& e) {
            EXPECT_EQ(e.Line(), 0);
            EXPECT_NE(std::string(e.what()).find("unknown scene format"), std::string::npos)
                << e.what();
            EXPECT_NE(std::string(e.what()).find("expected .nff or .obj"), std::string::npos);
        }
    }
}

TEST_F(NffLoadScene, UnreadableFile) {
    for (const std::string& path : {(dir_ / "missing.nff").string(), dir_.string() + "/x.obj"}) {
        try {
            LoadScene(path);
            ADD_FAILURE() << "no InputError for " << path;
        } catch (const InputError& e) {
            EXPECT_EQ(e.Line(), 0);
            EXPECT_EQ(e.File(), path);
            EXPECT_NE(std::string(e.what()).find("cannot open: No such file or directory"),
                      std::string::npos)
                << e.what();
        }
    }
    fs::create_directories(dir_ / "adir.nff");
    try {
        LoadScene((dir_ / "adir.nff").string());
        ADD_FAILURE() << "no InputError for a directory";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("cannot open: "), std::string::npos) << e.what();
    }
}

TEST_F(NffLoadScene, ErrorsNameTheFile) {
    std::string path = Write("bad.nff", kView + "s 0 0 0 0\n");
    try {
        LoadNff(path);
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.File(), path);
        EXPECT_EQ(std::string(e.what()).rfind(path + ":8: ", 0), 0u) << e.what();
    }
}

}  // namespace
}  // namespace setmpi
