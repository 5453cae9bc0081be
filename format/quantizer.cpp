#include "format/quantizer.h"

#include <algorithm>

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

std::optional<uint16_t> finest_code_within(uint16_t finest, uint16_t coarsest, size_t budget,
                                           const std::function<size_t(uint16_t code)>& size_at) {
  if (size_at(coarsest) > budget) return std::nullopt;
  int good = coarsest, bad = -1;
  while (good > finest) {
    const int next = std::max(static_cast<int>(finest), good - 256);
    if (size_at(static_cast<uint16_t>(next)) <= budget) {
      good = next;
    } else {
      bad = next;
      break;
    }
  }
  while (bad >= 0 && good - bad > 1) {
    const int mid = bad + (good - bad) / 2;
    if (size_at(static_cast<uint16_t>(mid)) <= budget) good = mid;
    else bad = mid;
  }
  return static_cast<uint16_t>(good);
}

}  // namespace sphc::format
