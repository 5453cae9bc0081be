#include "mixture/families.h"

namespace sphc {

void register_mixture_models(Registry& registry) {
  registry.add(srbf_family());
  registry.add(mix_family());
}

}  // namespace sphc
