#include "grid/grid_families.h"

namespace sphc {

void register_grid_models(Registry& registry) {
  for (ModelFamily f : {polar_family(), polar_equal_area_family(), cube_family(), hemi_family(), octa_family(),
                        tetra_family(), icosa_family(), healpix_family(), isocube_family()}) {
    f.quantized = true;  // GridModel's quantized payload (grid_quantized.cpp) serves every grid
    registry.add(std::move(f));
  }
}

}  // namespace sphc
