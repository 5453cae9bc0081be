// core/sphere.h: spherical coordinates and orthonormal frames (survey Sec. 2.3, z up).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/sphere.h"

using namespace sphc;

namespace {
std::vector<Vec3> test_directions() {
  std::vector<Vec3> dirs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0},
                            {1e-12, 0, 1}, {0, -1e-12, -1}, {1e-300, -1e-300, 1}, {-1, -1e-17, 0},
                            {-1, 1e-17, 0}, {1, -1e-17, 0}, {1, -0.0, 0}, {0.6, 0.8, -0.0}};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (int i = 0; i < 2000; ++i) dirs.push_back(normalize(Vec3(g(rng), g(rng), g(rng))));
  for (auto& d : dirs) d = normalize(d);
  return dirs;
}
}  // namespace

TEST_CASE("to_spherical and from_spherical round trip, poles and phi wrap included", "[core]") {
  for (const Vec3& d : test_directions()) {
    const Spherical s = to_spherical(d);
    INFO(d.x << " " << d.y << " " << d.z);
    CHECK(s.theta >= 0.0);
    CHECK(s.theta <= kPi);
    CHECK(s.phi >= 0.0);
    CHECK(s.phi < kTwoPi);
    const Vec3 back = from_spherical(s);
    CHECK(length(back - d) < 1e-15);
  }
  // Poles: theta exactly 0 and pi.
  CHECK(to_spherical({0, 0, 1}).theta == 0.0);
  CHECK(to_spherical({0, 0, -1}).theta == kPi);
  // Just below phi = 2 pi (y a hair negative) wraps to a value < 2 pi, not to 2 pi itself.
  const Spherical wrap = to_spherical({1, -1e-17, 0});
  CHECK(wrap.phi < kTwoPi);
  CHECK(std::abs(std::remainder(wrap.phi, kTwoPi)) < 1e-16);
  // phi = pi is on the negative x axis from both sides.
  CHECK(to_spherical({-1, 1e-17, 0}).phi == Approx(kPi));
  CHECK(to_spherical({-1, -1e-17, 0}).phi == Approx(kPi));
}

TEST_CASE("from_spherical then to_spherical recovers the angles", "[core]") {
  for (int it = 1; it < 64; ++it) {
    for (int ip = 0; ip < 64; ++ip) {
      const double theta = kPi * it / 64, phi = kTwoPi * ip / 64;
      const Spherical s = to_spherical(from_spherical(theta, phi));
      CHECK(s.theta == Approx(theta).margin(1e-14));
      CHECK(std::abs(std::remainder(s.phi - phi, kTwoPi)) < 1e-13);
    }
  }
  // Near the poles theta keeps full relative precision (acos would lose it).
  const double tiny = 1e-9;
  CHECK(to_spherical(from_spherical(tiny, 1.0)).theta == Approx(tiny).epsilon(1e-12));
  CHECK(kPi - to_spherical(from_spherical(kPi - tiny, 1.0)).theta == Approx(tiny).epsilon(1e-6));
}

TEST_CASE("Frame::around is a right-handed orthonormal frame for every c, +-z included", "[core]") {
  for (const Vec3& c : test_directions()) {
    const Frame f = Frame::around(c);
    INFO(c.x << " " << c.y << " " << c.z);
    CHECK(std::abs(length(f.t) - 1) < 1e-14);
    CHECK(std::abs(length(f.b) - 1) < 1e-14);
    CHECK(std::abs(dot(f.t, f.b)) < 1e-14);
    CHECK(std::abs(dot(f.t, f.c)) < 1e-14);
    CHECK(std::abs(dot(f.b, f.c)) < 1e-14);
    CHECK(length(cross(f.t, f.b) - c) < 1e-14);
    // to_world inverts to_local.
    const Vec3 v(0.3, -0.5, 0.7);
    CHECK(length(f.to_world(f.to_local(v)) - v) < 1e-14);
    CHECK(length(f.to_world({0, 0, 1}) - c) < 1e-15);
  }
}

TEST_CASE("Frame::around is continuous away from the equator and flips across it", "[core]") {
  // Duff et al.'s branch on sign(c.z) makes the frame jump where c.z changes sign; the header
  // documents this, and users (the SSIM pattern) must not depend on the tangent's azimuth.
  const double eps = 1e-7;
  for (double z : {0.9, 0.3, -0.3, -0.9, 0.999999, -0.999999}) {
    const Vec3 c = normalize(Vec3(0.4, std::sqrt(std::max(0.0, 1 - z * z - 0.16)), z));
    const Vec3 c2 = normalize(c + Vec3(eps, -eps, eps));
    CHECK(length(Frame::around(c).t - Frame::around(c2).t) < 1e-5);
  }
  const Frame up = Frame::around({1, 0, 1e-300});
  const Frame down = Frame::around({1, 0, -1e-300});
  CHECK(length(up.t - down.t) > 1.0);
}

TEST_CASE("domains", "[core]") {
  CHECK(in_domain(Domain::kHemisphere, {0, 0, 0}));
  CHECK_FALSE(in_domain(Domain::kHemisphere, {0, 0, -1e-300}));
  CHECK(in_domain(Domain::kSphere, {0, 0, -1}));
  CHECK(domain_solid_angle(Domain::kSphere) == 4 * kPi);
  CHECK(domain_solid_angle(Domain::kHemisphere) == 2 * kPi);
  CHECK(domain_from_string("hemi") == Domain::kHemisphere);
  CHECK(domain_from_string("sphere") == Domain::kSphere);
  CHECK_FALSE(domain_from_string("torus").has_value());
  CHECK(to_string(Domain::kHemisphere) == "hemi");
}
