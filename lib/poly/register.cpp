#include "poly/poly_families.h"

namespace sphc {

void register_poly_models(Registry& registry) {
  registry.add(sh_family());
  registry.add(hsh_family());
  registry.add(hbasis_family());
  registry.add(zernike_family());
  registry.add(makhotkin_family());
}

}  // namespace sphc
