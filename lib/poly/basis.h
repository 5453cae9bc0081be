// A polynomial basis (survey Sec. 4): a fixed, finite set of real functions b_i on the sphere
// or the upper hemisphere, evaluated for batches of directions.
//
// Each family file defines its basis and exposes a factory here, so tests can check
// orthonormality and closed forms of every basis independently of fitting and storage.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>

#include "core/sphere.h"

namespace sphc {

class Basis {
 public:
  virtual ~Basis() = default;
  virtual int bands() const = 0;
  // Number of basis functions (= coefficients per channel).
  virtual size_t size() const = 0;
  // The band index l of function i (Eq. 10's window acts per band).
  virtual int band(size_t i) const = 0;
  // The domain on which the functions are defined and (if orthonormal()) orthonormal under dω.
  virtual Domain domain() const = 0;
  virtual bool orthonormal() const = 0;
  // values[i * stride + k] = b_i(dirs[k]) for every i < size(), k < dirs.size() <= kMaxBatch,
  // dirs.size() <= stride. Directions are unit vectors; hemispherical bases evaluate a
  // direction below the horizon at its mirror image (x, y, -z), so their output stays finite
  // and continuous everywhere.
  virtual void eval(std::span<const Vec3> dirs, double* values, size_t stride) const = 0;

  // Separable bases: b_i(theta, phi) = Theta_i(theta) A_{m_i}(phi), with A_m(phi) = cos(m phi)
  // for m > 0, 1 for m = 0 and sin(|m| phi) for m < 0 (phi = atan2(y, x)). A row of an
  // equirect target has one theta, so projection there needs one Fourier sum per row and order
  // instead of every function at every texel (poly/projection.cpp).
  virtual bool separable() const { return false; }
  // Separable bases only (programmer error otherwise): m_i of function i ...
  virtual int azimuthal_order(size_t i) const;
  // ... and values[i * stride + k] = Theta_i at (cos theta, sin theta) = (t[k], s[k]) for
  // count <= kMaxBatch, i.e. b_i where A_{m_i} = 1.
  virtual void eval_polar(size_t count, const double* t, const double* s, double* values, size_t stride) const;

  static constexpr size_t kMaxBatch = 64;
};

// Real spherical harmonics (Sec. 4.2) with n bands: y_l^m, index l (l + 1) + m; see sh.cpp for
// normalization (orthonormal on the sphere) and the Condon-Shortley phase (included).
std::unique_ptr<Basis> make_sh_basis(int bands);

// SH restricted to the upper hemisphere for the survey's extensions f(pi - theta, phi) =
// -f(theta, phi) (odd) or = +f (even): only the functions of matching z-parity (l + m odd, or
// even) survive, and sqrt(2) y_l^m of one parity is orthonormal on the hemisphere.
enum class ShParity { kOdd, kEven };
std::unique_ptr<Basis> make_sh_parity_basis(int bands, ShParity parity);
// All n^2 SH functions on the hemisphere (not orthogonal there: fit by least squares).
std::unique_ptr<Basis> make_sh_on_hemisphere_basis(int bands);

// Hemispherical harmonics (Sec. 4.3, Gautron et al. 2004), orthonormal on the hemisphere.
std::unique_ptr<Basis> make_hsh_basis(int bands);

// Generalized H basis (Sec. 4.4): normalized on the hemisphere, orthogonal only for 2 bands
// (H4) and the H6 subset; fit by least squares.
std::unique_ptr<Basis> make_hbasis(int bands);
// The survey's H6 (Habel and Wimmer 2010): H_0^0, H_1^{-1,0,1}, H_2^{-2,2}.
std::unique_ptr<Basis> make_h6_basis();

// Zernike polynomials on the hemisphere (Sec. 4.5) with r = sqrt(2) sin(theta / 2);
// n (n + 1) / 2 functions, ANSI index j = (l (l + 2) + m) / 2. Orthonormal on the hemisphere.
std::unique_ptr<Basis> make_zernike_basis(int bands);

// Makhotkin's basis (Sec. 4.6), normalized; orthogonal only under the weight 1 + x,
// x = 2 cos(theta) - 1. With ortho, the survey's orthogonalized form (times sqrt(1 + x)),
// renormalized so that it is orthonormal on the hemisphere.
std::unique_ptr<Basis> make_makhotkin_basis(int bands, bool ortho);

}  // namespace sphc

namespace sphc {

// For hemispherical bases: z' = |z| (directions below the horizon are mirrored) and 1 - z'
// computed as (x^2 + y^2) / (1 + z'), accurate next to the pole where 1 - z' cancels.
struct HemisphereCoordinates {
  double z, one_minus_z;
};
inline HemisphereCoordinates hemisphere_coordinates(const Vec3& d) {
  const double z = d.z < 0 ? -d.z : d.z;
  return {z, (d.x * d.x + d.y * d.y) / (1 + z)};
}

// Survey checks, exposed for the tests:
// The squared hemisphere norm of the survey's H_l^m (Eq. 14 with K~ of Eq. 13), before the
// renormalization make_hbasis applies.
double hbasis_survey_norm_squared(int l, int m);
// Makhotkin's adjoint Jacobi function J_l^m(x) of Sec. 4.6, unscaled, by the (corrected)
// recursion; and the normalization C_l^m of the survey's table, integrated numerically.
double makhotkin_j(int l, int m, double x);
double makhotkin_normalization(int l, int m);

}  // namespace sphc
