// The scene of a distributed run, read once: the host loads and prepares it and broadcasts
// the result (dist/scene_transfer.h); a bad file stops every rank with the host's message.
#pragma once

#include "common/scene/setup.h"

namespace setmpi {

// Collective: every rank calls it. Throws on every rank what the host's PrepareScene threw
// for bad input (InputError on the host, UsageError with its message elsewhere: both exit 2,
// and only the host prints). The other ranks get no warnings: the host prints them.
PreparedScene ShareScene(const SceneSettings& settings, int rank);

}  // namespace setmpi
