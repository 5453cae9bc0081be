#include "wavelet/wavelet_families.h"

#include "wavelet/icosahedron.h"

namespace sphc {

int auto_wavelet_levels(const Target& target) {
  int levels = 1;
  while (levels < kMaxAutoLevels &&
         static_cast<double>(icosahedron::kFaceCount) * static_cast<double>(size_t{1} << (2 * levels)) <
             2.0 * static_cast<double>(target.size())) {
    ++levels;
  }
  return levels;
}

void register_wavelet_models(Registry& registry) {
  registry.add(haar_family());
  registry.add(linear_wavelet_family());
  registry.add(wavelet2d_family());
}

}  // namespace sphc
