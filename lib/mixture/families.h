// The mixture families (survey Sec. 5); register_mixture_models (model/registry.h) adds both.
#pragma once

#include "model/registry.h"

namespace sphc {

ModelFamily srbf_family();
ModelFamily mix_family();

}  // namespace sphc
