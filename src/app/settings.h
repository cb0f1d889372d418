// Each layer's share of the command line: the program builds the small settings struct a
// layer takes (the Renderer, the accelerator factory, the scene set-up, the roles) from the
// parsed Options, so that no layer below src/app sees the whole command line.
#pragma once

#include "app/options.h"
#include "common/factory/accel_settings.h"
#include "common/render/render_settings.h"
#include "common/scene/scene_settings.h"
#include "common/set/set_options.h"
#include "dist/dist_settings.h"

namespace setmpi {

RenderSettings RenderSettingsOf(const Options& options);
// The SET options the command line asks for.
SetOptions SetOptionsOf(const Options& options);
AccelSettings AccelSettingsOf(const Options& options);
SceneSettings SceneSettingsOf(const Options& options);
RoleSettings RoleSettingsOf(const Options& options);

}  // namespace setmpi
