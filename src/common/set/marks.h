// The markings of dissertation chapter 6, in their exact (continuous) form: instead of marking
// the cells of a slice, the mark a cell would carry is computed at the point where the ray
// crosses it (the limit the dissertation notes for cells shrunk to points). A mark may only
// drop a candidate when it proves the ray misses it, with margins that cover the rounding of
// the primitive's own test, so SET's answers stay those of brute force.
//
// - Sphere (6.2), `--marking sphere`: Lemma 7 and Lemma 11 are false as stated (the tests
//   hold the counterexamples); the corrected lemma used here is proved at SetMarks::ProvesMiss.
// - Plane side (6.3, Lemmas 15-19), `--marking plane`: a planar primitive is tested only when
//   the ray crosses its plane inside its extent, i.e. when the extent's entry and exit points
//   lie on different sides ("1T" then "2T", or a "12T" cell).
// - The new marking (7.16), `--marking new`: a planar primitive is marked on the boxes it
//   passes through instead of its whole cubical extent (ExtentPieces).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"

namespace setmpi {

// Bits of SetOptions::marking; cubical extents (5.4.2) are always on.
enum MarkingBits : uint8_t {
    kMarkSphere = 1,  // 6.2: the central slices' Not-Sure-Hit cells, corrected
    kMarkPlane = 2,   // 6.3: 1T / 2T / 12T plane-side marks and the Lemma 19 filter
    kMarkNew = 4,     // 7.16: planar primitives marked on the boxes they pass through
};
constexpr uint8_t kMarkAll = kMarkSphere | kMarkPlane | kMarkNew;

// Parses "cubical", or a comma list of "sphere", "plane" and "new" ("all" for every one);
// false on anything else.
bool ParseMarking(const std::string& text, uint8_t& marking);
std::string MarkingName(uint8_t marking);

class SetMarks {
public:
    SetMarks() = default;
    SetMarks(const Scene& scene, uint8_t marking);
    bool Any() const { return marking_ != 0; }

    // Whether the marks prove that the ray o + t d misses primitive `id`, whose extent (the
    // box `extent`) it is inside at `tIn` (entering it there, or starting in it). `tol` is
    // the walk's point tolerance at tIn.
    bool ProvesMiss(uint32_t id, const Vec3& o, const Vec3& d, float tIn, const Aabb& extent,
                    float scale) const;
    size_t Bytes() const { return planes_.size() * sizeof(Plane) + kind_.size(); }

private:
    struct Plane {
        Vec3 n{0.0f};  // unit normal
        float dist = 0;  // n . x = dist on the plane
    };
    enum Kind : uint8_t { kNone, kSphereKind, kPlaneKind };
    const Scene* scene_ = nullptr;
    uint8_t marking_ = 0;
    std::vector<uint8_t> kind_;   // per primitive
    std::vector<Plane> planes_;   // per primitive (planar ones)
};

}  // namespace setmpi
