#include "grid/grid_families.h"

namespace sphc {

void register_grid_models(Registry& registry) {
  registry.add(polar_family());
  registry.add(polar_equal_area_family());
  registry.add(cube_family());
  registry.add(hemi_family());
  registry.add(octa_family());
  registry.add(tetra_family());
  registry.add(icosa_family());
  registry.add(healpix_family());
  registry.add(isocube_family());
}

}  // namespace sphc
