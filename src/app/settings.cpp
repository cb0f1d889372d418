#include "app/settings.h"

namespace setmpi {

RoleSettings RoleSettingsOf(const Options& o) {
    RoleSettings r;
    r.render = o.render;
    r.dist = o.dist;
    return r;
}

}  // namespace setmpi
