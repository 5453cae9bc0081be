// Spherical coordinates, frames, domains and integration (survey Sec. 2.3, 2.4).
// Convention: theta is the zenith angle from +z in [0, pi], phi = atan2(y, x) in [0, 2pi).
#pragma once

#include <numbers>
#include <optional>
#include <string>
#include <string_view>

#include "core/vec3.h"

namespace sphc {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr double kFourPi = 4.0 * std::numbers::pi;

struct Spherical {
  double theta = 0;  // zenith, [0, pi]
  double phi = 0;    // azimuth, [0, 2pi)
};

// theta = acos(z) loses precision near the poles; atan2 of (sin, cos) does not.
Spherical to_spherical(const Vec3& d);
// phi alone (to_spherical(d).phi): one atan2 where theta is not needed.
double azimuth(const Vec3& d);
Vec3 from_spherical(double theta, double phi);
inline Vec3 from_spherical(const Spherical& s) { return from_spherical(s.theta, s.phi); }

// A right-handed orthonormal frame (t, b, c) around the unit vector c (Duff et al. 2017,
// "Building an orthonormal basis, revisited"). Singularity-free, but t and b jump where c.z
// changes sign (the method branches on sign(c.z)): do not rely on the tangents' azimuth being
// continuous across the equator.
struct Frame {
  Vec3 t, b, c;
  static Frame around(const Vec3& c);
  Vec3 to_local(const Vec3& v) const { return {dot(v, t), dot(v, b), dot(v, c)}; }
  Vec3 to_world(const Vec3& l) const { return t * l.x + b * l.y + c * l.z; }
};

// The domain a function is represented on. Hemi is z >= 0 (survey Sec. 6.2).
// Values are pinned: they are stored in blobs.
enum class Domain : unsigned char { kSphere = 0, kHemisphere = 1 };

std::string_view to_string(Domain d);
std::optional<Domain> domain_from_string(std::string_view s);  // "sphere" | "hemi"
inline bool in_domain(Domain domain, const Vec3& d) { return domain == Domain::kSphere || d.z >= 0.0; }
inline double domain_solid_angle(Domain domain) { return domain == Domain::kSphere ? kFourPi : kTwoPi; }

}  // namespace sphc
