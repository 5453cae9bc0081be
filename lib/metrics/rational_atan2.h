// atan2 within 2 ulp of libm's, inline and in less than half its time (bench_metrics
// BM_Atan2): the SSIM's equirect lookups near the poles take two each (pixel_cones.cpp).
// Moshier's Cephes rational approximation of atan on [0, 0.66] (relative error 2.6e-18), after
// Cephes' reduction of atan(|y| / |x|) to that interval with one division; the constants pi/2,
// pi/4 and pi are added in two parts (the double nearest and the rest), so the reduction costs
// little more than the last rounding. Tested against std::atan2 (tests/metrics).
#pragma once

#include <cmath>

namespace sphc {

namespace rational_atan2_detail {

inline constexpr double kPiHi = 3.141592653589793116, kPiLo = 1.2246467991473531772e-16;
inline constexpr double kPiO2Hi = 1.5707963267948966192, kPiO2Lo = 6.123233995736765886e-17;
inline constexpr double kPiO4Hi = 0.78539816339744830962, kPiO4Lo = 3.061616997868382943e-17;
inline constexpr double kTan3PiO8 = 2.41421356237309504880;

// atan(t) for |t| <= 0.66: t + t^3 P(t^2) / Q(t^2).
inline double atan_reduced(double t) {
  const double z = t * t;
  const double p =
      (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
       1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                     4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z + 1.945506571482613964425e2;
  return t + t * z * (p / q);
}

}  // namespace rational_atan2_detail

// atan2(y, x) for finite y, x, with libm's signs and zeros: atan2(+-0, +0) = +-0,
// atan2(+-0, -0) = +-pi. Infinities and NaN are not handled.
inline double rational_atan2(double y, double x) {
  using namespace rational_atan2_detail;
  const double ay = std::abs(y), ax = std::abs(x);
  // atan(ay / ax) = base + tail, base a multiple of pi/4 rounded (0, pi/4, pi/2), tail the rest.
  double base, tail;
  if (ay > kTan3PiO8 * ax) {  // ax = 0 included
    base = kPiO2Hi;
    tail = atan_reduced(-ax / ay) + kPiO2Lo;
  } else if (ay > 0.66 * ax) {
    base = kPiO4Hi;
    tail = atan_reduced((ay - ax) / (ay + ax)) + kPiO4Lo;
  } else {
    base = 0;
    tail = ay == 0 ? 0.0 : atan_reduced(ay / ax);
  }
  const double angle = std::signbit(x) ? (kPiHi - base) + (kPiLo - tail) : base + tail;
  return std::copysign(angle, y);
}

}  // namespace sphc
