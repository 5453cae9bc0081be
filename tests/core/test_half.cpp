// core/half.h against Imath's half (OpenEXR's reference implementation of IEEE binary16).
#include <catch2/catch.hpp>

#include <Imath/half.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/half.h"

using namespace sphc;

namespace {
uint32_t bits_of(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  return x;
}
float float_of(uint32_t x) {
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}
bool is_nan_half(uint16_t h) { return (h & 0x7C00u) == 0x7C00u && (h & 0x3FFu) != 0; }

// Compares float -> half with Imath on one float: same bits, or both NaN.
void check_to_half(float f) {
  const uint16_t ours = float_to_half(f);
  const uint16_t theirs = Imath::half(f).bits();
  if (std::isnan(f)) {
    REQUIRE(is_nan_half(ours));
    REQUIRE((ours & 0x8000u) == (bits_of(f) >> 16 & 0x8000u));
  } else if (ours != theirs) {
    INFO("float bits " << bits_of(f));
    REQUIRE(ours == theirs);
  }
}
}  // namespace

TEST_CASE("half_to_float agrees with Imath for all 65536 halves", "[core]") {
  for (uint32_t h = 0; h < 0x10000u; ++h) {
    Imath::half ref;
    ref.setBits(static_cast<uint16_t>(h));
    const float ours = half_to_float(static_cast<uint16_t>(h));
    const float theirs = static_cast<float>(ref);
    INFO("half bits " << h);
    if (std::isnan(theirs)) {
      REQUIRE(std::isnan(ours));
    } else {
      REQUIRE(bits_of(ours) == bits_of(theirs));  // also tells -0 from +0
    }
    // Every half survives the round trip half -> float -> half, NaNs as NaNs.
    if (is_nan_half(static_cast<uint16_t>(h))) REQUIRE(is_nan_half(float_to_half(ours)));
    else REQUIRE(float_to_half(ours) == h);
  }
}

TEST_CASE("float_to_half agrees with Imath at every rounding boundary", "[core]") {
  // For each pair of adjacent halves: the midpoint (ties go to even) and the floats on both
  // sides of it, plus the halves themselves. This covers subnormals, the normal range, the
  // overflow threshold 65520 and both signs.
  for (uint32_t h = 0; h < 0x7C00u; ++h) {
    for (uint32_t sign : {0u, 0x8000u}) {
      const float lo = half_to_float(static_cast<uint16_t>(h | sign));
      const float hi = half_to_float(static_cast<uint16_t>((h + 1) | sign));  // 0x7C00 is Inf
      const double mid_d = (static_cast<double>(lo) + static_cast<double>(hi)) / 2.0;
      const float mid = static_cast<float>(mid_d);
      REQUIRE(static_cast<double>(mid) == mid_d);  // midpoints of halves are exact floats
      check_to_half(lo);
      check_to_half(mid);
      check_to_half(std::nextafter(mid, 0.0f));
      check_to_half(std::nextafter(mid, std::numeric_limits<float>::infinity() * (sign ? -1.0f : 1.0f)));
    }
  }
  // Explicit cases: RNE ties, smallest subnormal, overflow, specials.
  CHECK(float_to_half(1.0f + 1.0f / 2048) == 0x3C00u);          // tie below: to even (1.0)
  CHECK(float_to_half(1.0f + 3.0f / 2048) == 0x3C02u);          // tie: to even upwards
  CHECK(float_to_half(std::ldexp(1.0f, -24)) == 0x0001u);       // smallest subnormal
  CHECK(float_to_half(std::ldexp(1.0f, -25)) == 0x0000u);       // half of it: tie to even 0
  CHECK(float_to_half(std::ldexp(1.5f, -25)) == 0x0001u);
  CHECK(float_to_half(65504.0f) == 0x7BFFu);
  CHECK(float_to_half(65519.996f) == 0x7BFFu);
  CHECK(float_to_half(65520.0f) == 0x7C00u);                    // ties to even: Inf
  CHECK(float_to_half(-std::numeric_limits<float>::infinity()) == 0xFC00u);
  CHECK(float_to_half(-0.0f) == 0x8000u);
  CHECK(is_nan_half(float_to_half(std::numeric_limits<float>::quiet_NaN())));
  CHECK(is_nan_half(float_to_half(float_of(0x7F800001u))));     // signalling NaN with low payload stays NaN
}

TEST_CASE("float_to_half agrees with Imath on a dense sweep of all floats", "[core]") {
  // Every 4099th float bit pattern (about a million), covering every exponent and both signs.
  for (uint64_t x = 0; x <= 0xFFFFFFFFull; x += 4099) check_to_half(float_of(static_cast<uint32_t>(x)));
}
