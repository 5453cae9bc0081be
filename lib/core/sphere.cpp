#include "core/sphere.h"

#include <cmath>

namespace sphc {

Spherical to_spherical(const Vec3& d) {
  const double r_xy = std::hypot(d.x, d.y);
  Spherical s;
  s.theta = std::atan2(r_xy, d.z);
  s.phi = azimuth(d);
  return s;
}

double azimuth(const Vec3& d) {
  double phi = std::atan2(d.y, d.x);
  if (phi < 0) phi += kTwoPi;
  if (phi >= kTwoPi) phi -= kTwoPi;  // -0 and tiny negatives round up to 2pi
  return phi;
}

Vec3 from_spherical(double theta, double phi) {
  const double st = std::sin(theta);
  return {st * std::cos(phi), st * std::sin(phi), std::cos(theta)};
}

Frame Frame::around(const Vec3& c) {
  const double sign = std::copysign(1.0, c.z);
  const double a = -1.0 / (sign + c.z);
  const double b = c.x * c.y * a;
  Frame f;
  f.c = c;
  f.t = Vec3(1.0 + sign * c.x * c.x * a, sign * b, -sign * c.x);
  f.b = Vec3(b, sign + c.y * c.y * a, -c.y);
  return f;
}

std::string_view to_string(Domain d) { return d == Domain::kSphere ? "sphere" : "hemi"; }

std::optional<Domain> domain_from_string(std::string_view s) {
  if (s == "sphere") return Domain::kSphere;
  if (s == "hemi" || s == "hemisphere") return Domain::kHemisphere;
  return std::nullopt;
}

}  // namespace sphc
