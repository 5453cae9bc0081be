// One term of an interpolation: value index and weight. Grid reconstructions are sums of taps.
#pragma once

#include <cstdint>

namespace sphc {

struct Tap {
  uint32_t index = 0;
  double weight = 0;
};

// The most taps any grid interpolation produces (bilinear: 4, barycentric: 3).
inline constexpr int kMaxTaps = 8;

}  // namespace sphc
