#include "metrics/pixel_cones.h"

#include <algorithm>
#include <cmath>
#include <experimental/simd>
#include <utility>

#include "image/cube_geometry.h"
#include "image/equirect_geometry.h"
#include "metrics/rational_atan2.h"

namespace sphc {

namespace {

// The equirect inverse mapping of a lookup o near a pixel centre c, relative to c. With
// (r, z) = (sin theta, cos theta) of o and of c, the polar angle of o is theta_c + d_theta,
//   sin d_theta = r_o z_c - z_o r_c,  cos d_theta = r_o r_c + z_o z_c,
// and its azimuth phi_c + d_phi, tan d_phi = (o . e_phi) / (o . e_r) with the unit vectors
// e_r = (cos phi_c, sin phi_c, 0), e_phi = (-sin phi_c, cos phi_c, 0). Pixel (i, j)'s centre
// sits at pixel coordinates (i, j), so o sits at (i - d_phi W / 2 pi, j + d_theta H / pi).
// |d_theta| <= the angle w between o and c (1 degree for the survey's cone), so d_theta is the
// short series of asin; |d_phi| <= asin(sin w / sin theta_c) is small except within a few cone
// radii of the poles (10 degrees for the survey's cone), where both are rational_atan2. The
// lookups land where lookup_taps() puts them up to rounding of the pixel coordinates (an
// absolute error of 1e-16 in an angle is 1e-13 pixel at 4096 x 2048, below the spacing of
// doubles near x = 4096, 9e-13), not bit for bit.

// asin(s) for |s| <= kSmallSine: the Taylor series to s^9; the first term left out, 63/2816 s^11,
// is below 3e-19 relative. Estrin's scheme, for a shorter chain of roundings than Horner's.
constexpr double kSmallSine = 0.02;
template <class T>
T asin_small(T s) {
  const T z = s * s, z2 = z * z;
  const T p = (1.0 / 6 + z * (3.0 / 40)) + z2 * (5.0 / 112 + z * (35.0 / 1152));
  return s + s * z * p;
}

// atan(t) for |t| <= kSmallTangent: the Taylor series to t^17; the first term left out, t^19 / 19,
// is below 6e-20 relative. Estrin's scheme.
constexpr double kSmallTangent = 0.1;
template <class T>
T atan_small(T t) {
  const T z = t * t, z2 = z * z, z4 = z2 * z2;
  const T p = ((-1.0 / 3 + z * (1.0 / 5)) + z2 * (-1.0 / 7 + z * (1.0 / 9))) +
              z4 * ((-1.0 / 11 + z * (1.0 / 13)) + z2 * (-1.0 / 15 + z * (1.0 / 17)));
  return t + t * z * p;
}

// Lookups in blocks of lanes (two on plain x86-64, where std::experimental::simd is SSE2): the
// per-lookup arithmetic without branches. Each lane does the scalar code's operations in its
// order, so lanes give the scalar results.
namespace stdx = std::experimental;
using Lanes = stdx::native_simd<double>;
constexpr int kLanes = static_cast<int>(Lanes::size());

struct LanesVec {
  Lanes x, y, z;
};

// Frame::to_world() of directions [n, n + kLanes), the same sums in the same order.
LanesVec to_world(const Frame& f, const double* lx, const double* ly, const double* lz, int n) {
  const Lanes x(lx + n, stdx::element_aligned), y(ly + n, stdx::element_aligned), z(lz + n, stdx::element_aligned);
  return {f.t.x * x + f.b.x * y + f.c.x * z, f.t.y * x + f.b.y * y + f.c.y * z, f.t.z * x + f.b.z * y + f.c.z * z};
}

}  // namespace

PixelCones::PixelCones(const SphericalImage& layout, std::vector<Vec3> directions)
    : layout_(&layout), width_(layout.width()), height_(layout.height()),
      per_face_(static_cast<size_t>(layout.width()) * layout.height()), directions_(std::move(directions)) {
  // The pattern by component, padded to whole blocks of lanes with +z (lookups nobody reads).
  const size_t padded = (directions_.size() + kLanes - 1) / kLanes * kLanes;
  for (size_t n = 0; n < padded; ++n) {
    const Vec3 d = n < directions_.size() ? directions_[n] : Vec3(0, 0, 1);
    lx_.push_back(d.x);
    ly_.push_back(d.y);
    lz_.push_back(d.z);
  }
  if (layout.geometry() == ImageGeometry::kCube) {
    for (size_t t = 0; t < per_face_; ++t) solid_angles_.push_back(layout.pixel_solid_angle(t));
    return;
  }
  double widest = 0;  // the largest angle between a direction and +z
  for (const Vec3& d : directions_) widest = std::max(widest, angle_between(d, Vec3(0, 0, 1)));
  // A margin of 1e-6 relative for the rounding of the lookups' coordinates.
  const double sin_widest = std::sin(widest) * (1 + 1e-6);
  const bool small_cone = widest < 0.5 && sin_widest <= kSmallSine;
  // SphericalImage::pixel_direction()'s angles and from_spherical()'s sin and cos of them.
  for (int j = 0; j < height_; ++j) {
    const double theta = kPi * (j + 0.5) / height_;
    row_sin_.push_back(std::sin(theta));
    row_cos_.push_back(std::cos(theta));
    // Within angle w of a centre at polar angle theta > w, azimuths differ by at most
    // asin(sin w / sin theta).
    near_rows_.push_back(small_cone && sin_widest < row_sin_.back() * std::sin(std::atan(kSmallTangent)));
    solid_angles_.push_back(layout.pixel_solid_angle(layout.index(0, 0, j)));
  }
  for (int i = 0; i < width_; ++i) {
    const double phi = kTwoPi * (0.5 - (i + 0.5) / width_);
    column_cos_.push_back(std::cos(phi));
    column_sin_.push_back(std::sin(phi));
  }
}

PixelCones::Lookups PixelCones::lookups() const {
  const size_t k = directions_.size();
  Lookups l;
  l.taps.resize(4 * k);
  l.counts.resize(k);
  l.x.resize(lx_.size());
  l.y.resize(lx_.size());
  return l;
}

Vec3 PixelCones::centre(size_t pixel) const {
  if (layout_->geometry() == ImageGeometry::kCube) return layout_->pixel_direction(pixel);
  const size_t j = pixel / static_cast<size_t>(width_), i = pixel % static_cast<size_t>(width_);
  const double st = row_sin_[j];
  return {st * column_cos_[i], st * column_sin_[i], row_cos_[j]};
}

double PixelCones::solid_angle(size_t pixel) const {
  if (layout_->geometry() == ImageGeometry::kCube) return solid_angles_[pixel % per_face_];
  return solid_angles_[pixel / static_cast<size_t>(width_)];
}

void PixelCones::around(size_t pixel, const Vec3& centre, Lookups& out) const {
  if (layout_->geometry() == ImageGeometry::kCube) {
    around_cube(static_cast<int>(pixel / per_face_), centre, out);
  } else {
    around_equirect(static_cast<int>(pixel % width_), static_cast<int>(pixel / width_), centre, out);
  }
}

// The lookups' positions first, in blocks of lanes, then their taps.
void PixelCones::around_equirect(int i, int j, const Vec3& centre, Lookups& out) const {
  const Frame frame = Frame::around(centre);
  if (near_rows_[j]) {
    equirect_points_near(i, j, frame, out);
  } else {
    equirect_points_polar(i, j, frame, out);
  }
  const int k = directions();
  for (int n = 0; n < k; ++n) {
    out.counts[n] = equirect_bilinear_taps(width_, height_, {out.x[n], out.y[n]}, &out.taps[4 * n]);
  }
}

void PixelCones::equirect_points_near(int i, int j, const Frame& frame, Lookups& out) const {
  const double r_c = row_sin_[j], z_c = row_cos_[j];
  const double cos_c = column_cos_[i], sin_c = column_sin_[i];
  const double x_per_radian = width_ / kTwoPi, y_per_radian = height_ / kPi;
  const int padded = static_cast<int>(lx_.size());
  for (int n = 0; n < padded; n += kLanes) {
    const LanesVec o = to_world(frame, lx_.data(), ly_.data(), lz_.data(), n);
    const Lanes r_o = stdx::sqrt(o.x * o.x + o.y * o.y);
    const Lanes sin_dt = r_o * z_c - o.z * r_c;
    const Lanes tangential = cos_c * o.y - sin_c * o.x, radial = cos_c * o.x + sin_c * o.y;
    const Lanes x = static_cast<double>(i) - atan_small(tangential / radial) * x_per_radian;
    const Lanes y = static_cast<double>(j) + asin_small(sin_dt) * y_per_radian;
    x.copy_to(&out.x[n], stdx::element_aligned);
    y.copy_to(&out.y[n], stdx::element_aligned);
  }
}

void PixelCones::equirect_points_polar(int i, int j, const Frame& frame, Lookups& out) const {
  const double r_c = row_sin_[j], z_c = row_cos_[j];
  const double cos_c = column_cos_[i], sin_c = column_sin_[i];
  const double x_per_radian = width_ / kTwoPi, y_per_radian = height_ / kPi;
  const int k = directions();
  for (int n = 0; n < k; ++n) {
    const Vec3 o = frame.to_world(directions_[n]);
    const double r_o = std::sqrt(o.x * o.x + o.y * o.y);
    const double d_theta = rational_atan2(r_o * z_c - o.z * r_c, r_o * r_c + o.z * z_c);
    const double d_phi = rational_atan2(cos_c * o.y - sin_c * o.x, cos_c * o.x + sin_c * o.y);
    out.x[n] = i - d_phi * x_per_radian;
    out.y[n] = j + d_theta * y_per_radian;
  }
}

// Most lookups fall on the centre's face, inside a bilinear square of four texels of it:
// cube_local_point() and cube_local_taps() reduced to that case (cube_coord()'s expressions, so
// the same bits; clamping to the face cannot happen there). The rest take the general path.
void PixelCones::around_cube(int face, const Vec3& centre, Lookups& out) const {
  const Frame frame = Frame::around(centre);
  switch (face >> 1) {
    case 0: cube_points<0>(face, frame, out); break;
    case 1: cube_points<1>(face, frame, out); break;
    default: cube_points<2>(face, frame, out); break;
  }
  const int n = width_;
  const int k = directions();
  for (int m = 0; m < k; ++m) {
    Tap* t = &out.taps[4 * m];
    const double x = out.x[m], y = out.y[m];
    const int i0 = floor_to_int(x), j0 = floor_to_int(y);
    if (i0 >= 0 && j0 >= 0 && i0 + 1 < n && j0 + 1 < n) {
      const double fx = x - i0, fy = y - j0;
      const uint32_t base = static_cast<uint32_t>((static_cast<size_t>(face) * n + j0) * n + i0);
      t[0] = {base, (1 - fx) * (1 - fy)};
      t[1] = {base + 1, fx * (1 - fy)};
      t[2] = {base + static_cast<uint32_t>(n), (1 - fx) * fy};
      t[3] = {base + static_cast<uint32_t>(n) + 1, fx * fy};
      out.counts[m] = 4;
    } else {
      out.counts[m] = cube_local_taps(n, cube_local_point(n, frame.to_world(directions_[m])), t);
    }
  }
}

// The texel coordinates (cube_geometry.h) on `face` (major axis kAxis) of the lookups, or
// (-2, -2), outside the face, where cube_coord() puts a lookup on another face (its tie rule: x
// before y before z).
template <int kAxis>
void PixelCones::cube_points(int face, const Frame& frame, Lookups& out) const {
  const Lanes::mask_type positive((face & 1) != 0);
  const double n = width_;
  const int padded = static_cast<int>(lx_.size());
  for (int b = 0; b < padded; b += kLanes) {
    const LanesVec o = to_world(frame, lx_.data(), ly_.data(), lz_.data(), b);
    const Lanes ax = stdx::abs(o.x), ay = stdx::abs(o.y), az = stdx::abs(o.z);
    const auto x_major = ax >= ay && ax >= az;
    const Lanes zero = 0.0;
    Lanes pu, pv;
    Lanes::mask_type on;
    if constexpr (kAxis == 0) {
      on = x_major && ((o.x > zero) == positive);
      pu = -o.z / o.x;
      pv = o.y / ax;
    } else if constexpr (kAxis == 1) {
      on = !x_major && ay >= az && ((o.y > zero) == positive);
      pu = o.x / ay;
      pv = -o.z / o.y;
    } else {
      on = !x_major && !(ay >= az) && ((o.z > zero) == positive);
      pu = -o.x / o.z;
      pv = o.y / az;
    }
    Lanes x = (pu * 0.5 + 0.5) * n - 0.5, y = (pv * 0.5 + 0.5) * n - 0.5;
    stdx::where(!on, x) = -2.0;
    stdx::where(!on, y) = -2.0;  // not the quotients' infinities or NaN
    x.copy_to(&out.x[b], stdx::element_aligned);
    y.copy_to(&out.y[b], stdx::element_aligned);
  }
}

}  // namespace sphc
