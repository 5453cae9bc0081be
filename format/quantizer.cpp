#include "format/quantizer.h"

namespace sphc::format {

uint16_t code_at_most(double step) {
  if (!(step >= step_from_code(0))) return 0;
  // Monotone codes: bisect for the last code whose step does not exceed `step`.
  uint32_t lo = 0, hi = 65536;
  while (hi - lo > 1) {
    const uint32_t mid = (lo + hi) / 2;
    if (step_from_code(static_cast<uint16_t>(mid)) <= step) lo = mid;
    else hi = mid;
  }
  return static_cast<uint16_t>(lo);
}

}  // namespace sphc::format
