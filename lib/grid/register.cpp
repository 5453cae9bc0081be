#include "grid/grid_families.h"

namespace sphc {

void register_grid_models(Registry& registry) {
  registry.add(cube_family());
}

}  // namespace sphc
