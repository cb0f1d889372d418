#include "common/geometry/scene.h"

#include <cmath>

#include "common/util/errors.h"

namespace setmpi {
namespace {

using DAabb = std::pair<DVec3, DVec3>;

void Extend(DAabb& b, const DVec3& p) {
    b.first = glm::min(b.first, p);
    b.second = glm::max(b.second, p);
}

// The box of a disc of radius r centred at c with unit normal a: r * sqrt(1 - a_i^2) per axis.
void ExtendDisc(DAabb& b, const DVec3& c, const DVec3& a, double r) {
    const DVec3 e = r * glm::sqrt(glm::max(DVec3(0.0), DVec3(1.0) - a * a));
    Extend(b, c - e);
    Extend(b, c + e);
}

// Newell's normal: right for any simple polygon, convex or not, oriented by its winding.
DVec3 NewellNormal(const std::vector<DVec3>& v) {
    DVec3 n(0.0);
    const DVec3 ref = v[0];
    for (size_t i = 0; i < v.size(); ++i) {
        const DVec3 a = v[i] - ref, b = v[(i + 1) % v.size()] - ref;
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    return n;
}

// A polygon whose area is negligible against its own size: left out of the structures.
bool ZeroArea(const DVec3& newell, const std::vector<DVec3>& v) {
    double maxEdge2 = 0.0;
    for (size_t i = 0; i < v.size(); ++i) {
        const DVec3 e = v[(i + 1) % v.size()] - v[i];
        maxEdge2 = std::max(maxEdge2, glm::dot(e, e));
    }
    return !(glm::length(newell) > 1e-10 * maxEdge2);
}

Vec3 ToLocal(const DVec3& p, const DVec3& origin) { return Vec3(p - origin); }

// Beyond kMaxSceneCoordinate the float local frame would overflow: name the primitive's line.
void CheckRange(const SceneDesc& desc, const PrimDesc& pd, const DAabb& b) {
    const double m = std::max(glm::max(glm::abs(b.first).x, glm::abs(b.second).x),
                              std::max(std::max(std::abs(b.first.y), std::abs(b.second.y)),
                                       std::max(std::abs(b.first.z), std::abs(b.second.z))));
    if (m > kMaxSceneCoordinate) {
        throw InputError(desc.path, pd.line,
                         "primitive reaches beyond the traceable range of +-1e30");
    }
}

}  // namespace

size_t Scene::CountKind(PrimKind k) const {
    size_t n = 0;
    for (const PrimRef& p : prims) n += (p.kind == k);
    return n;
}

Scene BuildScene(const SceneDesc& desc, const BuildOptions& options) {
    Scene scene;
    scene.path = desc.path;
    scene.camera = desc.camera;
    scene.background = desc.background;
    scene.materials = desc.materials;
    if (scene.materials.empty()) scene.materials.push_back(Material{});

    // World bounds in double, to choose the local origin.
    const DVec3 big(std::numeric_limits<double>::max());
    std::vector<DAabb> worldBounds(desc.prims.size(), DAabb{big, -big});
    std::vector<bool> degenerate(desc.prims.size(), false);
    DAabb all{big, -big};
    for (size_t id = 0; id < desc.prims.size(); ++id) {
        const PrimDesc& pd = desc.prims[id];
        DAabb& b = worldBounds[id];
        switch (pd.kind) {
            case PrimKind::kSphere: {
                const SphereDesc& s = desc.spheres[pd.index];
                const double r = std::abs(s.radius);
                Extend(b, s.center - DVec3(r));
                Extend(b, s.center + DVec3(r));
                degenerate[id] = !(r > 0.0);
                break;
            }
            case PrimKind::kTriangle:
            case PrimKind::kPolygon: {
                const PolygonDesc& p = desc.polygons[pd.index];
                for (const DVec3& v : p.vertices) Extend(b, v);
                degenerate[id] = p.vertices.size() < 3 || ZeroArea(NewellNormal(p.vertices), p.vertices);
                break;
            }
            case PrimKind::kCone: {
                const ConeDesc& c = desc.cones[pd.index];
                const DVec3 axis = c.apex - c.base;
                const double h = glm::length(axis);
                if (!(h > 0.0) ||
                    (c.baseRadius == 0.0 && c.apexRadius == 0.0)) {
                    degenerate[id] = true;
                    Extend(b, c.base);
                    break;
                }
                ExtendDisc(b, c.base, axis / h, std::abs(c.baseRadius));
                ExtendDisc(b, c.apex, axis / h, std::abs(c.apexRadius));
                break;
            }
        }
        CheckRange(desc, pd, b);
        if (!degenerate[id]) {
            Extend(all, b.first);
            Extend(all, b.second);
        }
    }
    scene.origin = all.first.x <= all.second.x ? 0.5 * (all.first + all.second) : DVec3(0.0);
    const DVec3 o = scene.origin;

    for (const LightDesc& l : desc.lights) {
        scene.lights.push_back(Light{ToLocal(l.position, o), l.color, l.hasColor});
    }

    scene.prims.resize(desc.prims.size());
    scene.primBounds.resize(desc.prims.size());
    scene.normalOffset.assign(desc.prims.size(), UINT32_MAX);
    for (size_t id = 0; id < desc.prims.size(); ++id) {
        const PrimDesc& pd = desc.prims[id];
        PrimRef& ref = scene.prims[id];
        ref.kind = pd.kind;
        ref.material = pd.material < scene.materials.size() ? pd.material : 0;
        const Material& m = scene.materials[ref.material];
        const bool transmitter = m.transmittance > 0.0f;
        bool isPatch = false;
        if (pd.kind == PrimKind::kTriangle || pd.kind == PrimKind::kPolygon) {
            isPatch = !desc.polygons[pd.index].normals.empty();
        }
        if (transmitter || options.twoSided == TwoSided::kAll ||
            (options.twoSided == TwoSided::kPatches && isPatch)) {
            ref.flags |= kTwoSided;
            if (!transmitter) ref.flags |= kOpaqueTwoSided;
        }
        if (degenerate[id]) {
            ref.flags |= kDegenerate;
            ++scene.nDegenerate;
        }

        switch (pd.kind) {
            case PrimKind::kSphere: {
                const SphereDesc& s = desc.spheres[pd.index];
                if (s.radius < 0.0) ref.flags |= kInsideVisible;
                ref.index = uint32_t(scene.spheres.size());
                scene.spheres.push_back(Sphere{ToLocal(s.center, o), float(std::abs(s.radius))});
                break;
            }
            case PrimKind::kTriangle: {
                const PolygonDesc& p = desc.polygons[pd.index];
                ref.index = uint32_t(scene.triangles.size());
                scene.triangles.push_back(Triangle{ToLocal(p.vertices[0], o),
                                                   ToLocal(p.vertices[1], o),
                                                   ToLocal(p.vertices[2], o)});
                break;
            }
            case PrimKind::kPolygon: {
                const PolygonDesc& p = desc.polygons[pd.index];
                Polygon poly;
                DVec3 n = NewellNormal(p.vertices);
                const double len = glm::length(n);
                n = len > 0.0 ? n / len : DVec3(0, 0, 1);
                poly.normal = Vec3(n);
                const DVec3 an = glm::abs(n);
                poly.dropAxis = an.x > an.y ? (an.x > an.z ? 0 : 2) : (an.y > an.z ? 1 : 2);
                poly.firstVertex = uint32_t(scene.polygonVertices.size());
                poly.nVertices = uint32_t(p.vertices.size());
                for (const DVec3& v : p.vertices) scene.polygonVertices.push_back(ToLocal(v, o));
                poly.planeD = glm::dot(poly.normal, scene.polygonVertices[poly.firstVertex]);
                ref.index = uint32_t(scene.polygons.size());
                scene.polygons.push_back(poly);
                break;
            }
            case PrimKind::kCone: {
                const ConeDesc& c = desc.cones[pd.index];
                if (c.baseRadius < 0.0 && c.apexRadius < 0.0) ref.flags |= kInsideVisible;
                const DVec3 axis = c.apex - c.base;
                const double h = glm::length(axis);
                Cone cone;
                cone.base = ToLocal(c.base, o);
                cone.axis = h > 0.0 ? Vec3(axis / h) : Vec3(0, 0, 1);
                cone.height = float(h);
                cone.baseRadius = float(std::abs(c.baseRadius));
                cone.apexRadius = float(std::abs(c.apexRadius));
                ref.index = uint32_t(scene.cones.size());
                scene.cones.push_back(cone);
                break;
            }
        }
        if (pd.kind == PrimKind::kTriangle || pd.kind == PrimKind::kPolygon) {
            const PolygonDesc& p = desc.polygons[pd.index];
            if (!p.normals.empty() && p.normals.size() == p.vertices.size()) {
                scene.normalOffset[id] = uint32_t(scene.vertexNormals.size());
                for (const DVec3& n : p.normals) {
                    const double len = glm::length(n);
                    scene.vertexNormals.push_back(len > 0 ? Vec3(n / len) : Vec3(0));
                }
            }
        }

        // The local box, rounded outward by a relative margin so that no float hit point
        // on the primitive falls outside it.
        if (!degenerate[id]) {
            Aabb lb;
            lb.Extend(Vec3(worldBounds[id].first - o));
            lb.Extend(Vec3(worldBounds[id].second - o));
            scene.primBounds[id] = lb.Inflated(4.0f * Gamma(3));
            scene.bounds.Extend(scene.primBounds[id]);
        }
    }
    return scene;
}

}  // namespace setmpi
