// The equirect (latitude-longitude) pixel grid of SphericalImage (convention in spherical_image.h)
// as continuous pixel coordinates and bilinear taps, inline: SphericalImage::lookup_taps() is
// equirect_bilinear_taps(equirect_pixel_point(to_spherical(d))), and callers with their own
// (faster) inverse mapping to (theta, phi) share the rest.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/sphere.h"
#include "core/tap.h"

namespace sphc {

// floor(v) as an int, for |v| < 2^31 (std::floor is a library call on plain x86-64).
inline int floor_to_int(double v) {
  const int t = static_cast<int>(v);
  return t - (v < t ? 1 : 0);
}

// Continuous pixel coordinates of s on a width x height equirect: pixel (i, j)'s centre is at
// (x, y) = (i, j); x in [-0.5, width - 0.5), y in [-0.5, height - 0.5].
struct EquirectPoint {
  double x = 0, y = 0;
};
inline EquirectPoint equirect_pixel_point(int width, int height, const Spherical& s) {
  double u = 0.5 - s.phi / kTwoPi;
  u -= floor_to_int(u);
  return {u * width - 0.5, s.theta / kPi * height - 0.5};
}

// The four bilinear taps at p (weights in the order (i0, j0), (i0 + 1, j0), (i0, j0 + 1),
// (i0 + 1, j0 + 1)), wrapping around in x; past a pole the neighbouring row is the same row half
// a turn away.
inline int equirect_bilinear_taps(int width, int height, const EquirectPoint& p, Tap* taps) {
  const int i0 = floor_to_int(p.x), j0 = floor_to_int(p.y);
  const double fx = p.x - i0, fy = p.y - j0;
  const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  if (i0 >= 0 && j0 >= 0 && i0 + 1 < width && j0 + 1 < height) {  // no wrap, no pole
    const uint32_t base = static_cast<uint32_t>(static_cast<size_t>(j0) * width + i0);
    const uint32_t next_row = base + static_cast<uint32_t>(width);
    taps[0] = {base, w[0]};
    taps[1] = {base + 1, w[1]};
    taps[2] = {next_row, w[2]};
    taps[3] = {next_row + 1, w[3]};
    return 4;
  }
  auto index_of = [&](int i, int j) -> uint32_t {
    if (j < 0) { j = 0; i += width / 2; }
    if (j >= height) { j = height - 1; i += width / 2; }
    i %= width;
    if (i < 0) i += width;
    return static_cast<uint32_t>(static_cast<size_t>(j) * width + i);
  };
  taps[0] = {index_of(i0, j0), w[0]};
  taps[1] = {index_of(i0 + 1, j0), w[1]};
  taps[2] = {index_of(i0, j0 + 1), w[2]};
  taps[3] = {index_of(i0 + 1, j0 + 1), w[3]};
  return 4;
}

}  // namespace sphc
