// A scene as read from a file, in double precision and world coordinates, before any
// acceleration structure exists. Loaders (NFF, OBJ) produce it; BuildScene turns it into the
// float, rebased Scene that tracers use.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry/geometry.h"

namespace setmpi {

// NFF "f": colour, diffuse, specular, Phong exponent, transmittance, index of refraction.
struct Material {
    Vec3 color{1.0f};
    float kd = 1.0f;
    float ks = 0.0f;
    float shine = 1.0f;
    float transmittance = 0.0f;
    float ior = 1.0f;
};

// NFF "l": a positional light; the colour is optional in the file.
struct LightDesc {
    DVec3 position{0.0};
    Vec3 color{1.0f};
    bool hasColor = false;
};

// NFF "v". Vectors need not be normalised or perpendicular (NFF.TXT).
struct CameraDesc {
    DVec3 from{0.0, 0.0, 1.0};
    DVec3 at{0.0};
    DVec3 up{0.0, 1.0, 0.0};
    double angleDeg = 45.0;
    double hither = 0.0;
    int width = 512;
    int height = 512;
};

// Coordinates beyond this cannot be traced: the float local frame would overflow.
constexpr double kMaxSceneCoordinate = 1e30;

enum class PrimKind : uint8_t { kSphere, kTriangle, kPolygon, kCone };

struct SphereDesc {
    DVec3 center{0.0};
    double radius = 1.0;  // negative: only the inside is visible (NFF.TXT)
};

struct ConeDesc {
    DVec3 base{0.0};
    double baseRadius = 1.0;
    DVec3 apex{0.0, 0.0, 1.0};
    double apexRadius = 1.0;  // both radii negative: only the inside is visible
};

// "p" and "pp" (and OBJ faces): vertices in order, CCW seen from the front.
struct PolygonDesc {
    std::vector<DVec3> vertices;
    std::vector<DVec3> normals;  // one per vertex for "pp" and OBJ faces with normals, else empty
};

// One primitive in file order; its position in SceneDesc::prims is its id.
struct PrimDesc {
    PrimKind kind = PrimKind::kSphere;
    uint32_t index = 0;     // into spheres / cones / polygons (triangles are 3-vertex polygons)
    uint32_t material = 0;  // into materials
    int line = 0;           // source line, for messages
};

struct SceneDesc {
    std::string path;
    bool hasView = false;
    CameraDesc camera;
    Vec3 background{0.0f};
    std::vector<LightDesc> lights;
    std::vector<Material> materials;
    std::vector<SphereDesc> spheres;
    std::vector<ConeDesc> cones;
    std::vector<PolygonDesc> polygons;
    std::vector<PrimDesc> prims;
};

}  // namespace setmpi
