#include "common/scene/transform.h"

namespace setmpi {

void TransformScene(SceneDesc& desc, double scale, const DVec3& translate) {
    auto point = [&](DVec3& p) { p = scale * p + translate; };
    for (SphereDesc& s : desc.spheres) {
        point(s.center);
        s.radius *= scale;  // keeps its sign: the inside-visible mark
    }
    for (ConeDesc& c : desc.cones) {
        point(c.base);
        point(c.apex);
        c.baseRadius *= scale;
        c.apexRadius *= scale;
    }
    for (PolygonDesc& p : desc.polygons) {
        for (DVec3& v : p.vertices) point(v);
    }
    for (LightDesc& l : desc.lights) point(l.position);
    point(desc.camera.from);
    point(desc.camera.at);
    desc.camera.hither *= scale;
}

}  // namespace setmpi
