#include "poly/basis.h"

#include <cstdio>
#include <cstdlib>

namespace sphc {

// Callers check separable() first: reaching these is a programmer error.
int Basis::azimuthal_order(size_t) const {
  std::fprintf(stderr, "sphc: Basis::azimuthal_order called on a basis that is not separable\n");
  std::abort();
}

void Basis::eval_polar(size_t, const double*, const double*, double*, size_t) const {
  std::fprintf(stderr, "sphc: Basis::eval_polar called on a basis that is not separable\n");
  std::abort();
}

}  // namespace sphc
