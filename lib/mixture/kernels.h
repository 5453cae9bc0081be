// Lobe kernels of the mixture models (survey Sec. 5.1, 5.2): one interface for every kernel,
// in two forms each:
//   G  the unit-peak form the model evaluates (survey's G column; G(centre) = 1),
//   D  the normalized density EM works with (integral over the sphere = 1).
// For the Cos, vMF, Gaussian A, Abel-Poisson, anisotropic Cos, Kent and ASG kernels D is
// proportional to G. For Beckmann and GGX (isotropic and anisotropic) D carries the extra
// cos-theta factors of a microfacet density and G is the survey's simplified form.
//
// Every kernel is evaluated in the lobe's local frame: x = t.d, y = b.d, z = c.d and
// s2 = x^2 + y^2 = sin^2(theta), which stays accurate near the centre where 1 - z^2 does not.
// All kernels but vMF, Kent and Abel-Poisson are clamped to z > 0 (survey Sec. 5.1).
//
// Shape parameters are stored and optimized in unconstrained "sharpness" coordinates
// u1 (and u2 for anisotropic kernels): larger u is always a narrower lobe, and every u in
// [kMinU, kMaxU] is a valid kernel. Their map to the survey's parameters:
//   beckmann      lambda = e^-u (roughness)       ggx            lambda = e^-u (roughness)
//   cos           lambda = e^u  (exponent)        vmf, gauss     lambda = e^u
//   abel-poisson  lambda = 1 - e^-u               cos-aniso      alpha = e^u1, beta = e^u2
//   beckmann-aniso, ggx-aniso   alpha = e^u1, beta = e^u2 (1 / roughness^2 along t and b)
//   kent          kappa = e^u1, beta = kappa / 2 * logistic(u2)   (Kent's beta in [0, kappa/2))
//   asg           alpha = e^u1, beta = e^u2 (Xu et al.: z exp(-alpha x^2 - beta y^2))
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sphc::mixture {

// Pinned values: stored in blob configs.
enum class KernelType : uint8_t {
  kBeckmann = 0,
  kGgx = 1,
  kCos = 2,
  kVmf = 3,
  kGauss = 4,
  kAbelPoisson = 5,
  kCosAniso = 6,
  kBeckmannAniso = 7,
  kGgxAniso = 8,
  kKent = 9,
  kAsg = 10,
};

inline constexpr int kKernelCount = 11;
inline constexpr double kMinU = -6.0, kMaxU = 30.0;

std::string_view to_string(KernelType k);
std::optional<KernelType> kernel_from_string(std::string_view name);
std::vector<std::string> kernel_names();
std::vector<KernelType> all_kernels();
inline bool is_anisotropic(KernelType k) { return static_cast<int>(k) >= static_cast<int>(KernelType::kCosAniso); }
// True for kernels that vanish for z <= 0 (all but vMF, Kent and Abel-Poisson).
inline bool is_clamped(KernelType k) {
  return k != KernelType::kVmf && k != KernelType::kKent && k != KernelType::kAbelPoisson;
}
// Number of sharpness coordinates: 1 or 2.
inline int sharpness_count(KernelType k) { return is_anisotropic(k) ? 2 : 1; }
// Lowest valid u for the kernel (e.g. GGX's lambda <= 1 means u >= 0).
double min_u(KernelType k);

// The survey's parameters (lambda, or alpha and beta) from the sharpness coordinates.
struct SurveyParams {
  double a = 0, b = 0;
};
SurveyParams survey_params(KernelType k, double u1, double u2);

// Local coordinates of a direction in a lobe's frame.
struct Local {
  double x = 0, y = 0, z = 1, s2 = 0;
};

namespace detail {
// log(1 + v) / v, smooth through v = 0 (so that lambda' log z stays finite at the centre).
template <class T>
T log1p_over(const T& v) {
  using std::abs;
  using std::log1p;
  if (abs(v) < 1e-8) return T(1.0) - v * 0.5;
  return log1p(v) / v;
}
// 1 - z for the unit vector whose sine squared is s2: s2 / (1 + z) on the upper hemisphere.
template <class T>
T one_minus_z(const T& z, const T& s2) {
  if (z > T(0)) return s2 / (T(1.0) + z);
  return T(1.0) - z;
}
template <class T>
T logistic(const T& v) {
  using std::exp;
  return T(1.0) / (T(1.0) + exp(-v));
}
}  // namespace detail

// Kernel-specific constants derived once from (u1, u2), so that evaluation costs no exp of
// the parameters. Templated for Ceres' Jets.
template <class T>
struct Shape {
  T p = T(0), q = T(0), r = T(0);
};

template <class T>
Shape<T> shape_from_u(KernelType k, const T& u1, const T& u2) {
  using std::exp;
  switch (k) {
    case KernelType::kBeckmann:  // p = 1 / lambda^2
      return {exp(T(2.0) * u1), T(0), T(0)};
    case KernelType::kGgx: {  // p = lambda^2, q = log lambda^4
      return {exp(T(-2.0) * u1), T(-4.0) * u1, T(0)};
    }
    case KernelType::kAbelPoisson: {  // p = 1 - lambda = e^-u (exact), q = lambda, r = log (1 - lambda)^3
      const T one_minus_l = exp(-u1);
      return {one_minus_l, T(1.0) - one_minus_l, T(-3.0) * u1};
    }
    case KernelType::kKent: {  // p = kappa, q = beta
      const T kappa = exp(u1);
      return {kappa, kappa * T(0.5) * detail::logistic(u2), T(0)};
    }
    default:  // lambda, or alpha and beta
      return {exp(u1), is_anisotropic(k) ? exp(u2) : T(0), T(0)};
  }
}

// log G at local coordinates (x, y, z, s2); -infinity outside the support.
template <class T>
T log_g(KernelType k, const T& x, const T& y, const T& z, const T& s2, const Shape<T>& sh) {
  using std::log;
  using std::log1p;
  // s2 >= 1 only happens at z ~ 0 by rounding; it would make log1p(-s2) NaN.
  if (is_clamped(k) && (!(z > T(0)) || !(s2 < T(1.0)))) return T(-INFINITY);
  switch (k) {
    case KernelType::kBeckmann:  // -tan^2 / lambda^2
      return -(s2 / (z * z)) * sh.p;
    case KernelType::kGgx:  // lambda^4 / ((lambda^2 - 1) z^2 + 1)^2 (unit peak), (lambda^2-1) z^2 + 1 = lambda^2 z^2 + s2
      return sh.q - T(2.0) * log(sh.p * z * z + s2);
    case KernelType::kCos:  // lambda log z, log z = log1p(-s2) / 2
      return sh.p * T(0.5) * log1p(-s2);
    case KernelType::kVmf:  // lambda (z - 1)
      return -sh.p * detail::one_minus_z(z, s2);
    case KernelType::kGauss:
      return log(z) - sh.p * s2;
    case KernelType::kAbelPoisson:  // (1-l)^3 / ((1-l)^2 + 2 l (1 - z))^(3/2): stable as l -> 1
      return sh.r - T(1.5) * log(sh.p * sh.p + T(2.0) * sh.q * detail::one_minus_z(z, s2));
    case KernelType::kCosAniso:  // lambda' log z with lambda' = (alpha x^2 + beta y^2) / s2 (Eq. 19)
      return -(sh.p * x * x + sh.q * y * y) * T(0.5) * detail::log1p_over(-s2);
    case KernelType::kBeckmannAniso:  // -tan^2 (alpha cos^2 phi + beta sin^2 phi)
      return -(sh.p * x * x + sh.q * y * y) / (z * z);
    case KernelType::kGgxAniso:  // 1 / (z^2 + alpha x^2 + beta y^2)^2, unit peak
      return T(-2.0) * log(z * z + sh.p * x * x + sh.q * y * y);
    case KernelType::kKent:  // kappa (z - 1) + beta (y^2 - x^2): b is the major axis
      return -sh.p * detail::one_minus_z(z, s2) + sh.q * (y * y - x * x);
    case KernelType::kAsg:
      return log(z) - sh.p * x * x - sh.q * y * y;
  }
  return T(-INFINITY);
}

// G itself, 0 outside the support (also for Jets: no NaN derivatives there).
template <class T>
T eval_g(KernelType k, const T& x, const T& y, const T& z, const T& s2, const Shape<T>& sh) {
  using std::exp;
  if (is_clamped(k) && (!(z > T(1e-300)) || !(s2 < T(1.0)))) return T(0.0);
  return exp(log_g(k, x, y, z, s2, sh));
}

// log D: the normalized density at local coordinates; -infinity outside the support.
double log_d(KernelType k, const Local& l, double u1, double u2);
// The same with the normalization log_d_offset(k, u1, u2) precomputed (EM, quadrature).
double log_d_with_offset(KernelType k, const Local& l, const Shape<double>& shape, double offset);
// An upper bound of log D - offset over every direction at cosine z from the lobe centre,
// from z alone and without a transcendental function (log v <= v - 1, -log v <= 1/v - 1,
// the smaller of two anisotropic exponents): the sparse E-step (em.cpp) skips the exact
// density of lobes whose bound is already negligible at a sample.
// Inline: EM calls it for every sample and lobe.
inline double log_d_bound(KernelType k, double z, const Shape<double>& sh) {
  if (is_clamped(k) && !(z > 0)) return -INFINITY;
  const double s2 = std::max(1 - z * z, 0.0);
  switch (k) {
    case KernelType::kCos:  // lambda log z <= lambda (z - 1)
      return sh.p * (z - 1);
    case KernelType::kVmf:
      return -sh.p * (1 - z);
    case KernelType::kGauss:
      return (z - 1) - sh.p * s2;
    case KernelType::kBeckmann:  // -tan^2 / lambda^2 - 3 log z
      return -sh.p * s2 / (z * z) + 3 * (1 / z - 1);
    case KernelType::kGgx:  // q - 2 log(p z^2 + s2) + log z
      return sh.q + 2 * (1 / (sh.p * z * z + s2) - 1) + (z - 1);
    case KernelType::kAbelPoisson:
      return sh.r + 1.5 * (1 / (sh.p * sh.p + 2 * sh.q * (1 - z)) - 1);
    case KernelType::kCosAniso:  // (alpha x^2 + beta y^2) / s2 >= min(alpha, beta), log z <= 0
      return std::min(sh.p, sh.q) * (z - 1);
    case KernelType::kBeckmannAniso:
      return -std::min(sh.p, sh.q) * s2 / (z * z) + 3 * (1 / z - 1);
    case KernelType::kGgxAniso:
      return 2 * (1 / (z * z + std::min(sh.p, sh.q) * s2) - 1) + (z - 1);
    case KernelType::kKent:  // y^2 - x^2 <= s2
      return -sh.p * (1 - z) + sh.q * s2;
    case KernelType::kAsg:
      return (z - 1) - std::min(sh.p, sh.q) * s2;
  }
  return INFINITY;
}
// log of the normalization: log D = log G + log_d_offset(...) for kernels whose D is
// proportional to G; for Beckmann and GGX log D = log G + log_d_offset + the cos factors
// (handled in log_d).
double log_d_offset(KernelType k, double u1, double u2);

// Mean of 1 - z under D for isotropic kernels, by quadrature (used to size lobes from
// spreads and to check M-steps). Monotone decreasing in u.
double mean_one_minus_z(KernelType k, double u1);
// The u1 whose D has mean(1 - z) = target (isotropic kernels; clamped to [min_u, kMaxU]).
double u_for_mean_one_minus_z(KernelType k, double target);

// exp(-|a|) I0(a): the exponentially scaled modified Bessel function (Abramowitz-Stegun 9.8.1-2).
double bessel_i0_scaled(double a);
// log of Kent's normalization c(kappa, beta) = integral of exp(kappa z + beta (y^2 - x^2)).
double kent_log_normalizer(double kappa, double beta);

}  // namespace sphc::mixture

namespace sphc::mixture {
// Second moments E[x^2], E[y^2] of the ASG density (the 1D azimuthal form of its normalizer).
void asg_moments(double alpha, double beta, double* ex2, double* ey2);
}  // namespace sphc::mixture
