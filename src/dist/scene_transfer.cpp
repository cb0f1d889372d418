#include "dist/scene_transfer.h"

#include <stdexcept>
#include <type_traits>

#include "common/util/byte_pack.h"

namespace setmpi {

// Every field travels as its bytes: a field added to Scene must be added here too (the
// round-trip test compares every field).
static_assert(std::is_trivially_copyable_v<CameraDesc> && std::is_trivially_copyable_v<Light> &&
              std::is_trivially_copyable_v<Material> && std::is_trivially_copyable_v<PrimRef> &&
              std::is_trivially_copyable_v<Polygon> && std::is_trivially_copyable_v<Cone>);

std::vector<char> PackScene(const Scene& s) {
    BytePacker p;
    p.PutVector(std::vector<char>(s.path.begin(), s.path.end()));
    p.Fields(s.origin, s.camera, s.background, s.lights, s.materials, s.prims, s.spheres,
             s.triangles, s.polygons, s.polygonVertices, s.cones, s.normalOffset,
             s.vertexNormals, s.primBounds, s.bounds, uint64_t(s.nDegenerate));
    return p.bytes;
}

Scene UnpackScene(const std::vector<char>& bytes) {
    ByteReader r(bytes);
    Scene s;
    const std::vector<char> path = r.GetVector<char>();
    s.path.assign(path.begin(), path.end());
    uint64_t nDegenerate = 0;
    r.Fields(s.origin, s.camera, s.background, s.lights, s.materials, s.prims, s.spheres,
             s.triangles, s.polygons, s.polygonVertices, s.cones, s.normalOffset,
             s.vertexNormals, s.primBounds, s.bounds, nDegenerate);
    s.nDegenerate = size_t(nDegenerate);
    if (!r.AtEnd()) throw std::runtime_error("packed scene: bytes left over");
    return s;
}

}  // namespace setmpi
