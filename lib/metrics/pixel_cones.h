// What compare_images() needs of each pixel of one image layout: its centre, its solid angle and
// the bilinear taps of the SSIM pattern around the centre, i.e. for each pattern direction l the
// taps of SphericalImage::lookup_taps() at Frame::around(centre).to_world(l). Computed from
// per-row, per-column or per-texel tables and without lookup_taps()' general inverse mapping
// (two libm atan2 and a hypot per equirect lookup, most of the metrics' time before). Centres
// and solid angles are SphericalImage's bit for bit, and so are cube taps; equirect taps agree
// up to rounding of the lookups' pixel coordinates (pixel_cones.cpp).
//
// Why every pixel has its own 32 lookups: rotating a pixel centre c about z by whole columns
// shifts the equirect grid onto itself, but Frame::around is not equivariant under that
// rotation R: around(R c) = R around(c) R^-1 for c.z > 0 and R around(c) R below, so the
// pattern seen from the next column is the shifted pattern turned by a column's angle in the
// local frame, not the shifted pattern. The same holds for the cube's symmetries. The metrics
// measure with that frame; what is shared is per row and column.
#pragma once

#include <cstddef>
#include <vector>

#include "core/sphere.h"
#include "core/tap.h"
#include "image/spherical_image.h"

namespace sphc {

class PixelCones {
 public:
  // `directions`: the pattern in the local frame of +z (SsimPattern::directions).
  PixelCones(const SphericalImage& layout, std::vector<Vec3> directions);

  // The lookups around one pixel: direction i's taps are taps[4 i .. 4 i + counts[i]).
  struct Lookups {
    std::vector<Tap> taps;
    std::vector<int> counts;
    std::vector<double> x, y;  // the lookups' pixel or texel coordinates (scratch)
  };
  Lookups lookups() const;

  int directions() const { return static_cast<int>(directions_.size()); }
  // SphericalImage::pixel_direction(pixel) and pixel_solid_angle(pixel).
  Vec3 centre(size_t pixel) const;
  double solid_angle(size_t pixel) const;
  // The lookups of every pattern direction around pixel's centre (centre(pixel)).
  void around(size_t pixel, const Vec3& centre, Lookups& out) const;

 private:
  void around_equirect(int i, int j, const Vec3& centre, Lookups& out) const;
  void equirect_points_near(int i, int j, const Frame& frame, Lookups& out) const;
  void equirect_points_polar(int i, int j, const Frame& frame, Lookups& out) const;
  void around_cube(int face, const Vec3& centre, Lookups& out) const;
  template <int kAxis>
  void cube_points(int face, const Frame& frame, Lookups& out) const;

  const SphericalImage* layout_;
  int width_, height_;
  size_t per_face_;
  std::vector<Vec3> directions_;
  std::vector<double> lx_, ly_, lz_;  // the same by component, padded to whole blocks of lanes
  // Solid angles: per row (equirect) or per texel of a face (cube, the same on all six).
  std::vector<double> solid_angles_;
  // Equirect: sin and cos of each row's theta and each column's phi (pixel centres), and per row
  // whether every lookup's polar angle is within asin(kSmallSine) and its azimuth within
  // atan(kSmallTangent) of its centre's.
  std::vector<double> row_sin_, row_cos_, column_cos_, column_sin_;
  std::vector<char> near_rows_;
};

}  // namespace sphc
