// The polynomial-basis families (survey Sec. 4). One function per basis; register_poly_models
// (registry.h) adds them all.
#pragma once

#include "model/registry.h"

namespace sphc {

// The default SH extension on the hemisphere, chosen by the measurement in docs/poly.md.
inline constexpr const char* kShDefaultHemi = "odd";

ModelFamily sh_family();
ModelFamily hsh_family();
ModelFamily hbasis_family();
ModelFamily zernike_family();
ModelFamily makhotkin_family();

}  // namespace sphc
