#include "poly/poly_families.h"

namespace sphc {

void register_poly_models(Registry& registry) {
  for (ModelFamily f : {sh_family(), hsh_family(), hbasis_family(), zernike_family(), makhotkin_family()}) {
    f.quantized = true;  // PolyModel's quantized payload serves every basis
    registry.add(std::move(f));
  }
}

}  // namespace sphc
