// The rays the SET exactness tests trace beyond testutil::RandomRays: origins inside extents,
// on extent faces and slice planes, far away, through slice corners (SpecialRays), and a
// mixture of both (MixedRays). Shared by the single-process and the distributed walks' tests.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"
#include "common/set/structure.h"
#include "support/random_scenes.h"

namespace setmpi::testutil {

std::array<std::vector<float>, 3> SlicePlanes(const SetStructure& set);

enum SpecialKind : uint32_t {
    kInsideExtent = 1,
    kOnExtentFaces = 2,
    kOnSlicePlanes = 4,
    kOnBoxFaces = 8,
    kFarAway = 16,
    kThroughSliceCorners = 32,
    kAllSpecial = 63,
};

// The rays RandomRays does not make: origins inside primitives' extents, on the faces, edges
// and corners of extents (on one to three slices at once), on two or three slice planes, on
// the faces of the scene box and of the structure's box, 1e3 scene sizes away, and rays from
// outside through points where three slices meet. Some become axis-parallel or get +-0
// components, some get a finite or a one-point interval.
std::vector<Ray> SpecialRays(const Scene& scene, const SetStructure& set, size_t n,
                             uint64_t seed, uint32_t kinds = kAllSpecial);

// Half RandomRays (with the structure's slice positions as its planes), half SpecialRays.
std::vector<Ray> MixedRays(const Scene& scene, size_t n, uint64_t seed);

// A spread and a clustered random scene (seeds `seed` and seed + 1, 3% degenerate), each with
// `nRays` mixed rays and brute force's answers: the cases of the slice walk's exactness tests.
struct LayoutCase {
    Scene scene;
    std::vector<Ray> rays;
    BruteAnswers brute;
};
std::vector<LayoutCase> SpreadAndClustered(size_t nPrims, uint64_t seed, size_t nRays);

}  // namespace setmpi::testutil
