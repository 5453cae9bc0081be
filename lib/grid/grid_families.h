// The grid families (survey Sec. 3). One function per mapping; register_grid_models adds them all.
#pragma once

#include "model/registry.h"

namespace sphc {

ModelFamily cube_family();

}  // namespace sphc
