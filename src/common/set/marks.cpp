#include "common/set/marks.h"

#include <cmath>
#include <sstream>


namespace setmpi {

bool ParseMarking(const std::string& text, uint8_t& marking) {
    marking = 0;
    if (text == "cubical") return true;
    if (text == "all") {
        marking = kMarkAll;
        return true;
    }
    std::stringstream in(text);
    std::string item;
    bool any = false;
    while (std::getline(in, item, ',')) {
        if (item == "sphere") {
            marking |= kMarkSphere;
        } else if (item == "plane") {
            marking |= kMarkPlane;
        } else if (item == "new") {
            marking |= kMarkNew;
        } else if (item != "cubical") {
            return false;
        }
        any = true;
    }
    return any;
}

std::string MarkingName(uint8_t marking) {
    if (marking == 0) return "cubical";
    std::string s;
    if (marking & kMarkSphere) s += "sphere";
    if (marking & kMarkPlane) s += s.empty() ? "plane" : ",plane";
    if (marking & kMarkNew) s += s.empty() ? "new" : ",new";
    return s;
}

SetMarks::SetMarks(const Scene& scene, uint8_t marking)
    : scene_(&scene), marking_(marking) {
    kind_.assign(scene.NumPrims(), kNone);
    planes_.assign((marking & kMarkPlane) ? scene.NumPrims() : 0, Plane{});
    for (uint32_t id = 0; id < scene.NumPrims(); ++id) {
        const PrimRef& p = scene.prims[id];
        if (p.flags & kDegenerate) continue;
        if (p.kind == PrimKind::kSphere && (marking & kMarkSphere)) {
            kind_[id] = kSphereKind;
        } else if (marking & kMarkPlane) {
            if (p.kind == PrimKind::kTriangle) {
                const Triangle& t = scene.triangles[p.index];
                const glm::dvec3 v0(t.v0), e1 = glm::dvec3(t.v1) - v0, e2 = glm::dvec3(t.v2) - v0;
                const glm::dvec3 n = glm::cross(e1, e2);
                const double len = glm::length(n);
                if (!(len > 0.0)) continue;
                planes_[id] = Plane{Vec3(n / len), float(glm::dot(n / len, v0))};
                kind_[id] = kPlaneKind;
            } else if (p.kind == PrimKind::kPolygon) {
                const Polygon& poly = scene.polygons[p.index];
                planes_[id] = Plane{poly.normal, poly.planeD};
                kind_[id] = kPlaneKind;
            }
        }
    }
}

// Margins: every quantity below is computed in double from the float ray, so the only
// rounding to cover is that of the primitive's own float test and of the walk's float
// crossing point, both a few ulps (6e-8) of the magnitudes involved. The margins are
// 1e-4 relative (and 1e-5 of the distances), over a hundred times that.
bool SetMarks::ProvesMiss(uint32_t id, const Vec3& of, const Vec3& df, float tIn,
                          const Aabb& extent, float scale) const {
    const uint8_t kind = kind_[id];
    if (kind == kNone) return false;
    const glm::dvec3 o(of), d(df);
    if (kind == kSphereKind) {
        // Corrected Lemma 11 (the Not-Sure-Hit cells of a central slice). Let the ray cross
        // the central slice perpendicular to axis a (the plane x_a = c_a through the centre
        // c) at q, at distance rho from c. Then the ray's line passes at least rho |d_a| / |d|
        // from c: with w = (q - c), which is perpendicular to e_a, the squared distance is
        // |w|^2 - (w . d / |d|)^2 >= |w|^2 - |w|^2 (1 - d_a^2 / |d|^2) = rho^2 d_a^2 / |d|^2,
        // since w . d = w . (d - d_a e_a) <= |w| sqrt(|d|^2 - d_a^2). So the ray misses the
        // sphere when rho |d_a| / |d| > r. The dissertation's NH cell ("outside r") is the
        // case |d_a| = |d| only: rays along the axis; Lemma 11's three-slice version is false
        // (SetSphereLemma11 holds a counterexample), and Lemma 7 is false (SetSphereLemma7).
        // The slice taken is the one of the ray's largest component, where |d_a| is largest.
        // The sphere's float test (l = f + b d, |l| > r) errs by a few ulps of |o - c|: the
        // margin covers it, so a sphere the mark drops is one the test would miss too.
        const Sphere& s = scene_->spheres[scene_->prims[id].index];
        const glm::dvec3 c(s.center);
        const glm::dvec3 ad = glm::abs(d);
        const int a = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
        const double tc = (c[a] - o[a]) / d[a];
        glm::dvec3 w = o + tc * d - c;
        w[a] = 0.0;
        const double rho = glm::length(w);
        const double r = double(s.radius);
        const double margin = 1e-4 * r + 1e-5 * glm::length(o - c);
        return rho * ad[a] / glm::length(d) > r + margin;
    }
    // Plane side (Lemmas 15-19). The planar primitive T lies in its plane P and inside its
    // extent; the ray is inside the extent from tIn (its crossing of the entry face, or its
    // start) to tOut (where it leaves through the nearest far face). The plane function
    // f(t) = n . (o + t d) - dist is linear in t: if f(tIn) and f(tOut) have the same sign
    // (the entry and exit cells are both "1T" or both "2T"), f keeps that sign on the
    // whole segment and the ray cannot cross P, so cannot hit T, inside the extent; a float
    // hit point of T lies inside the extent (its faces are moved outward for that) within a
    // few ulps of P. A "12T" cell is one where the sign is not sure: |f| within the margin.
    // With the new marking the test may be triggered by a later piece of the extent than
    // the one the ray enters first, so the segment starts where the ray enters the whole
    // extent (or at tIn, if earlier: a longer segment only makes the mark more careful).
    const Plane& pl = planes_[id];
    double tOut = kInf, tNear = -kInf;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) continue;
        const double far = d[a] > 0.0 ? double(extent.hi[a]) : double(extent.lo[a]);
        const double near = d[a] > 0.0 ? double(extent.lo[a]) : double(extent.hi[a]);
        tOut = std::min(tOut, (far - o[a]) / d[a]);
        tNear = std::max(tNear, (near - o[a]) / d[a]);
    }
    if (!(tOut < kInf)) return false;
    const double t0 = std::min(double(tIn), tNear);
    const glm::dvec3 n(pl.n);
    const double fIn = glm::dot(n, o + t0 * d) - double(pl.dist);
    const double fOut = glm::dot(n, o + tOut * d) - double(pl.dist);
    const double mag = std::max(std::max(std::abs(o.x), std::abs(o.y)), std::abs(o.z));
    const double margin = 1e-4 * (mag + std::abs(tOut) + std::abs(t0) + double(scale));
    return (fIn > margin && fOut > margin) || (fIn < -margin && fOut < -margin);
}

}  // namespace setmpi
