#include "poly/quadrature.h"

#include <cmath>

namespace sphc {

QuadratureRule gauss_legendre(int n) {
  QuadratureRule rule;
  rule.nodes.resize(n);
  rule.weights.resize(n);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    // Tricomi's initial guess, then Newton on P_n with its derivative from the recurrence.
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double derivative = 1;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      derivative = n * (x * p1 - p0) / (x * x - 1);
      const double step = p1 / derivative;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    // Recompute the derivative at the converged node for the weight.
    double p0 = 1, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    derivative = n * (x * p1 - p0) / (x * x - 1);
    const double w = 2 / ((1 - x * x) * derivative * derivative);
    rule.nodes[i] = x;
    rule.nodes[n - 1 - i] = -x;
    rule.weights[i] = rule.weights[n - 1 - i] = w;
  }
  if (n % 2 == 1) rule.nodes[n / 2] = 0;
  return rule;
}

SphereQuadrature product_quadrature(int n_z, int n_phi, Domain domain) {
  const QuadratureRule gl = gauss_legendre(n_z);
  // The hemisphere maps [-1, 1] onto z in [0, 1]: z = (x + 1) / 2, dz = dx / 2.
  const bool hemi = domain == Domain::kHemisphere;
  SphereQuadrature q;
  q.directions.reserve(static_cast<size_t>(n_z) * n_phi);
  q.weights.reserve(static_cast<size_t>(n_z) * n_phi);
  for (int i = 0; i < n_z; ++i) {
    const double z = hemi ? 0.5 * (gl.nodes[i] + 1) : gl.nodes[i];
    const double wz = hemi ? 0.5 * gl.weights[i] : gl.weights[i];
    const double rho = std::sqrt((1 - z) * (1 + z));
    for (int k = 0; k < n_phi; ++k) {
      const double phi = kTwoPi * (k + 0.5) / n_phi;
      q.directions.push_back({rho * std::cos(phi), rho * std::sin(phi), z});
      q.weights.push_back(wz * kTwoPi / n_phi);
    }
  }
  return q;
}

}  // namespace sphc
