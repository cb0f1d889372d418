// The roles' share of the command line. The other layers' settings structs are members of
// Options (app/options.h), which the program hands to each layer as they are.
#pragma once

#include "app/options.h"
#include "dist/dist_settings.h"

namespace setmpi {

RoleSettings RoleSettingsOf(const Options& options);

}  // namespace setmpi
