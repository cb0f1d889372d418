// What the float scene is built with beyond the parsed file: which faces count as hits.
// Apart from scene.h so that the command line (app/options.h) names it without the scene.
#pragma once

namespace setmpi {

// Options that change which faces are hits.
enum class TwoSided { kNone, kPatches, kAll };

struct BuildOptions {
    TwoSided twoSided = TwoSided::kNone;
};

}  // namespace setmpi
