#include "core/point_sets.h"

#include <cmath>

namespace sphc {
namespace {

// z = 1 - 2 xi covers [-1, 1]; on the hemisphere z = 1 - xi covers [0, 1] with equal area.
Vec3 to_direction(double xi, double zeta, Domain domain) {
  const double z = domain == Domain::kSphere ? 1.0 - 2.0 * xi : 1.0 - xi;
  const double r = std::sqrt(std::max(0.0, (1.0 - z) * (1.0 + z)));
  const double phi = kTwoPi * zeta;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

double radical_inverse_base2(unsigned i) {
  unsigned bits = i;
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return static_cast<double>(bits) * 2.3283064365386963e-10;  // / 2^32
}

std::vector<Vec3> golden_ratio_points(int n, Domain domain) {
  std::vector<Vec3> points;
  if (n <= 0) return points;
  points.reserve(static_cast<size_t>(n));
  const double golden = (1.0 + std::sqrt(5.0)) / 2.0;
  for (int i = 0; i < n; ++i) {
    const double xi = (i + 0.5) / n;
    const double zeta = std::fmod(golden * i, 1.0);
    points.push_back(to_direction(xi, zeta, domain));
  }
  return points;
}

std::vector<Vec3> hammersley_points(int n, Domain domain) {
  std::vector<Vec3> points;
  if (n <= 0) return points;
  points.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    points.push_back(to_direction((i + 0.5) / n, radical_inverse_base2(static_cast<unsigned>(i)), domain));
  }
  return points;
}

std::vector<Vec3> golden_ratio_points(int n) { return golden_ratio_points(n, Domain::kSphere); }
std::vector<Vec3> hammersley_points(int n) { return hammersley_points(n, Domain::kSphere); }

}  // namespace sphc
