// The scene as tracers see it: float geometry in a local frame rebased on the scene box,
// one record per primitive id, and the per-type data the intersection routines read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry/geometry.h"
#include "common/geometry/build_options.h"
#include "common/geometry/scene_desc.h"

namespace setmpi {

enum PrimFlags : uint8_t {
    kTwoSided = 1,       // front and back faces are hits (transmitters, --two-sided)
    kInsideVisible = 2,  // negative radius (spheres, cones): only the inside is a hit
    kDegenerate = 4,     // zero area or zero size: kept for its id, left out of the structures
    kOpaqueTwoSided = 8, // two-sided by --two-sided, not as a transmitter: one-sided to shadows
};

// What one primitive id refers to.
struct PrimRef {
    PrimKind kind = PrimKind::kSphere;
    uint8_t flags = 0;
    uint32_t index = 0;     // into the array of its kind
    uint32_t material = 0;  // into Scene::materials
};

struct Sphere {
    Vec3 center{0.0f};
    float radius = 1.0f;  // positive; the sign of the file's radius is in kInsideVisible
};

// A 3-vertex polygon, intersected with the watertight test of Woop, Benthin and Wald (2013).
struct Triangle {
    Vec3 v0{0.0f}, v1{0.0f}, v2{0.0f};
};

// A planar polygon of n >= 3 vertices (convex or not): plane hit, then a crossing-number
// point-in-polygon test in the plane's dominant projection.
struct Polygon {
    Vec3 normal{0.0f, 0.0f, 1.0f};  // unit, Newell's normal (oriented by the CCW winding)
    float planeD = 0.0f;             // dot(normal, p) = planeD on the plane
    uint32_t firstVertex = 0;        // into Scene::polygonVertices
    uint32_t nVertices = 0;
    uint8_t dropAxis = 2;            // the axis of the normal's largest component
};

// An open cone or cylinder (no end caps), radius varying linearly from base to apex.
struct Cone {
    Vec3 base{0.0f};
    Vec3 axis{0.0f, 0.0f, 1.0f};  // unit, base to apex
    float height = 1.0f;          // |apex - base|
    float baseRadius = 1.0f;      // absolute values
    float apexRadius = 1.0f;
};

// A light in the local frame.
struct Light {
    Vec3 position{0.0f};
    Vec3 color{1.0f};
    bool hasColor = false;  // given in the file (else the SPD share of intensity applies)
};

struct Scene {
    std::string path;
    DVec3 origin{0.0};  // world = origin + local; the centre of the scene box, in double
    CameraDesc camera;  // world coordinates, double
    Vec3 background{0.0f};
    std::vector<Light> lights;
    std::vector<Material> materials;

    std::vector<PrimRef> prims;  // indexed by primitive id
    std::vector<Sphere> spheres;
    std::vector<Triangle> triangles;
    std::vector<Polygon> polygons;
    std::vector<Vec3> polygonVertices;
    std::vector<Cone> cones;
    // Per-vertex normals of "pp" patches and OBJ faces, parallel to the vertices of the
    // primitive; indexed by primitive id through normalOffset (UINT32_MAX: none).
    std::vector<uint32_t> normalOffset;
    std::vector<Vec3> vertexNormals;

    std::vector<Aabb> primBounds;  // indexed by primitive id; empty box for degenerate ones
    Aabb bounds;                   // of all non-degenerate primitives
    size_t nDegenerate = 0;

    size_t NumPrims() const { return prims.size(); }
    size_t CountKind(PrimKind k) const;
};

// Converts a parsed scene to the tracers' form. Coordinates are rebased on the centre of the
// scene box in double before they are rounded to float, so a scene placed at 1e6 keeps the
// precision it has at the origin.
Scene BuildScene(const SceneDesc& desc, const BuildOptions& options);

}  // namespace setmpi
