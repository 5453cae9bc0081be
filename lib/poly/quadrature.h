// Quadrature rules for the polynomial bases: Gauss-Legendre on [-1, 1] and its product with the
// trapezoid rule in phi on the sphere or the upper hemisphere.
//
// Why: orthonormality and normalization constants must be checked (and, for Makhotkin and the
// generalized H basis, computed) far more accurately than pixel sums allow. An n-point
// Gauss-Legendre rule integrates polynomials of degree 2n - 1 in z = cos(theta) exactly; the
// trapezoid rule with k points integrates cos(m phi) cos(m' phi) exactly for m + m' < k.
#pragma once

#include <vector>

#include "core/sphere.h"

namespace sphc {

struct QuadratureRule {
  std::vector<double> nodes, weights;
};

// n-point Gauss-Legendre on [-1, 1] (Newton on the three-term recurrence, accurate to a few ulp).
QuadratureRule gauss_legendre(int n);

struct SphereQuadrature {
  std::vector<Vec3> directions;
  std::vector<double> weights;  // solid angles; they sum to the domain's solid angle
};

// Gauss-Legendre in z (over [-1, 1] on the sphere, [0, 1] on the hemisphere) times the
// trapezoid rule with n_phi points in phi.
SphereQuadrature product_quadrature(int n_z, int n_phi, Domain domain);

}  // namespace sphc
