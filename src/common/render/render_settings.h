// What the Renderer takes of the command line: the workload, the sampling and the shading
// controls (the command line's parser, app/options.cpp, fills the one in Options).
#pragma once

#include <cstdint>

namespace setmpi {

// The normal of the SPD shadow-ray test on transmitters (render/render.cpp).
enum class ShadowNormal { kFacing, kOutward };

// kSecondary is a traversal workload of rays born inside the scene: per pixel, the eye ray,
// then from its hit one ray in a random direction (into the normal's hemisphere) and one
// shadow ray per light.
enum class Mode { kShade, kPrimary, kSecondary };
enum class FovConvention { kEdges, kCenters };

struct RenderSettings {
    Mode mode = Mode::kShade;
    int spp = 1;
    float adaptive = 0.0f;  // sample spread below which a pixel stops (0: off)
    uint64_t seed = 1;
    int threads = 1;
    int maxDepth = 5;
    float cutoff = 0.0f;  // adaptive tree depth (0: off)
    bool aovCost = false;  // count each grid point's work (--aov cost)
    ShadowNormal shadowNormal = ShadowNormal::kFacing;
};

}  // namespace setmpi
