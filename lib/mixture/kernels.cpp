#include "mixture/kernels.h"

#include <algorithm>
#include <array>

#include "core/sphere.h"

namespace sphc::mixture {
namespace {

struct KernelInfo {
  KernelType type;
  std::string_view name;
};

constexpr std::array<KernelInfo, kKernelCount> kKernels = {{
    {KernelType::kBeckmann, "beckmann"},
    {KernelType::kGgx, "ggx"},
    {KernelType::kCos, "cos"},
    {KernelType::kVmf, "vmf"},
    {KernelType::kGauss, "gauss"},
    {KernelType::kAbelPoisson, "abel-poisson"},
    {KernelType::kCosAniso, "cos-aniso"},
    {KernelType::kBeckmannAniso, "beckmann-aniso"},
    {KernelType::kGgxAniso, "ggx-aniso"},
    {KernelType::kKent, "kent"},
    {KernelType::kAsg, "asg"},
}};

const KernelInfo& info(KernelType k) { return kKernels[static_cast<size_t>(k)]; }

// 8-point Gauss-Legendre on [-1, 1].
constexpr std::array<double, 8> kGlNodes = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                            -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                            0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kGlWeights = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                              0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                              0.2223810344533745, 0.1012285362903763};

// Integral over t = 1 - z in [0, 2] of h(t): geometric panels resolve lobes of any width
// from 1e-12 rad^2 to the whole sphere.
template <class F>
double integrate_one_minus_z(F&& h) {
  // Edges 2e-13 ... 2 with an extra edge at t = 1 (z = 0), where clamped kernels stop.
  std::vector<double> edges;
  for (int k = 0; k <= 26; ++k) edges.push_back(2.0 * std::pow(10.0, -13.0 + 0.5 * k));
  edges.push_back(1.0);
  edges.push_back(1.5);
  edges.push_back(2.0);
  std::sort(edges.begin(), edges.end());
  double sum = 0, lo = 0;
  for (const double hi : edges) {
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    for (size_t q = 0; q < kGlNodes.size(); ++q) sum += kGlWeights[q] * half * h(mid + half * kGlNodes[q]);
    lo = hi;
  }
  return sum;
}

// Z of the ASG kernel z exp(-alpha x^2 - beta y^2) on z > 0. With w = sin^2 theta,
// z dz = -dw / 2, so Z = 1/2 int_0^2pi (1 - e^-a) / a dphi with a = alpha cos^2 + beta sin^2:
// a smooth periodic integrand, for which the trapezoid rule converges geometrically.
double asg_log_normalizer(double alpha, double beta) {
  constexpr int kSteps = 1024;
  double sum = 0;
  for (int i = 0; i < kSteps; ++i) {
    const double phi = kTwoPi * (i + 0.5) / kSteps;
    const double c = std::cos(phi), s = std::sin(phi);
    const double a = alpha * c * c + beta * s * s;
    sum += a < 1e-12 ? 1.0 - 0.5 * a : -std::expm1(-a) / a;
  }
  return std::log(0.5 * sum * kTwoPi / kSteps);
}

// (1 - e^-a (1 + a)) / a^2 = int_0^1 w e^-wa dw.
double first_moment_exp(double a) {
  if (a < 1e-4) return 0.5 - a / 3.0;
  return -(std::expm1(-a) + a * std::exp(-a)) / (a * a);
}

double log_one_plus_exp(double v) { return v > 30 ? v : std::log1p(std::exp(v)); }

}  // namespace

std::string_view to_string(KernelType k) { return info(k).name; }

std::optional<KernelType> kernel_from_string(std::string_view name) {
  for (const auto& k : kKernels) {
    if (k.name == name) return k.type;
  }
  return std::nullopt;
}

std::vector<std::string> kernel_names() {
  std::vector<std::string> names;
  for (const auto& k : kKernels) names.emplace_back(k.name);
  return names;
}

std::vector<KernelType> all_kernels() {
  std::vector<KernelType> kernels;
  for (const auto& k : kKernels) kernels.push_back(k.type);
  return kernels;
}


double min_u(KernelType k) {
  switch (k) {
    case KernelType::kGgx:  // lambda = e^-u <= 1
    case KernelType::kGgxAniso:  // alpha, beta >= 1: wider lobes would peak off-centre
    case KernelType::kAbelPoisson:  // lambda = 1 - e^-u > 0
      return 1e-3;
    case KernelType::kBeckmann:  // very wide Beckmann lobes put their maximum off-centre (survey Fig. 18c)
      return -1.0;
    case KernelType::kKent:
      return kMinU;
    default:
      return kMinU;
  }
}

SurveyParams survey_params(KernelType k, double u1, double u2) {
  switch (k) {
    case KernelType::kBeckmann:
    case KernelType::kGgx:
      return {std::exp(-u1), 0};
    case KernelType::kAbelPoisson:
      return {-std::expm1(-u1), 0};
    case KernelType::kKent: {
      const double kappa = std::exp(u1);
      return {kappa, 0.5 * kappa / (1.0 + std::exp(-u2))};
    }
    default:
      return {std::exp(u1), is_anisotropic(k) ? std::exp(u2) : 0.0};
  }
}

double log_d_offset(KernelType k, double u1, double u2) {
  switch (k) {
    case KernelType::kBeckmann:  // D = G / (pi lambda^2 z^3)
      return -std::log(kPi) + 2.0 * u1;
    case KernelType::kGgx:  // D = G z / (pi lambda^2)
      return -std::log(kPi) + 2.0 * u1;
    case KernelType::kCos:  // (lambda + 1) / 2pi
      return log_one_plus_exp(u1) - std::log(kTwoPi);
    case KernelType::kVmf: {  // lambda / (2pi (1 - e^-2 lambda)), lambda -> 0 gives 1 / 4pi
      const double l = std::exp(u1);
      const double ratio = l < 1e-10 ? 0.5 + 0.5 * l : l / -std::expm1(-2.0 * l);
      return std::log(ratio) - std::log(kTwoPi);
    }
    case KernelType::kGauss: {  // lambda / (pi (1 - e^-lambda))
      const double l = std::exp(u1);
      const double ratio = l < 1e-10 ? 1.0 + 0.5 * l : l / -std::expm1(-l);
      return std::log(ratio) - std::log(kPi);
    }
    case KernelType::kAbelPoisson: {  // D / G = (1 + l) / (4 pi (1 - l)^2)
      const double l = -std::expm1(-u1);
      return std::log1p(l) - std::log(kFourPi) + 2.0 * u1;
    }
    case KernelType::kCosAniso:  // sqrt((alpha+1)(beta+1)) / 2pi
      return 0.5 * (log_one_plus_exp(u1) + log_one_plus_exp(u2)) - std::log(kTwoPi);
    case KernelType::kBeckmannAniso:  // sqrt(alpha beta) / (pi z^3)
    case KernelType::kGgxAniso:       // sqrt(alpha beta) z / pi
      return 0.5 * (u1 + u2) - std::log(kPi);
    case KernelType::kKent: {
      const auto p = survey_params(k, u1, u2);
      return p.a - kent_log_normalizer(p.a, p.b);
    }
    case KernelType::kAsg: {
      const auto p = survey_params(k, u1, u2);
      return -asg_log_normalizer(p.a, p.b);
    }
  }
  return 0;
}

double log_d_with_offset(KernelType k, const Local& l, const Shape<double>& shape, double offset) {
  const double lg = log_g(k, l.x, l.y, l.z, l.s2, shape);
  if (!(lg > -INFINITY)) return lg;
  double extra = 0;
  if (k == KernelType::kBeckmann || k == KernelType::kBeckmannAniso) extra = -3.0 * std::log(l.z);
  if (k == KernelType::kGgx || k == KernelType::kGgxAniso) extra = std::log(l.z);
  return lg + extra + offset;
}

double log_d(KernelType k, const Local& l, double u1, double u2) {
  return log_d_with_offset(k, l, shape_from_u(k, u1, u2), log_d_offset(k, u1, u2));
}

double bessel_i0_scaled(double a) {
  const double x = std::abs(a);
  if (x < 3.75) {
    const double t = (x / 3.75) * (x / 3.75);
    const double i0 = 1.0 + t * (3.5156229 + t * (3.0899424 + t * (1.2067492 + t * (0.2659732 + t * (0.0360768 + t * 0.0045813)))));
    return i0 * std::exp(-x);
  }
  const double t = 3.75 / x;
  return (0.39894228 + t * (0.01328592 + t * (0.00225319 + t * (-0.00157565 + t * (0.00916281 + t * (-0.02057706 + t * (0.02635537 + t * (-0.01647633 + t * 0.00392377)))))))) /
         std::sqrt(x);
}

// c(kappa, beta) = int exp(kappa z + beta (y^2 - x^2)) dw. The azimuthal integral of
// exp(-beta s2 cos 2 phi) is 2 pi I0(beta s2), so with t = 1 - z, s2 = t (2 - t):
// c e^-kappa = 2 pi int_0^2 exp(-kappa t + beta s2) i0e(beta s2) dt, whose exponent is <= 0
// for beta < kappa / 2: no overflow for any kappa (the survey's Bessel series overflows).
double kent_log_normalizer(double kappa, double beta) {
  const double integral = integrate_one_minus_z([&](double t) {
    const double s2 = t * (2.0 - t);
    return std::exp(-kappa * t + beta * s2) * bessel_i0_scaled(beta * s2);
  });
  return kappa + std::log(kTwoPi * integral);
}

double mean_one_minus_z(KernelType k, double u1) {
  // Isotropic: E[1 - z] = 2 pi int (1 - z) D(z) dz; local x = sin theta, y = 0.
  return kTwoPi * integrate_one_minus_z([&](double t) {
           const double z = 1.0 - t, s2 = t * (2.0 - t);
           const Local l{std::sqrt(s2), 0.0, z, s2};
           const double ld = log_d(k, l, u1, 0.0);
           return ld > -INFINITY ? t * std::exp(ld) : 0.0;
         });
}

double u_for_mean_one_minus_z(KernelType k, double target) {
  double lo = min_u(k), hi = kMaxU;
  if (!(target < mean_one_minus_z(k, lo))) return lo;
  if (!(target > mean_one_minus_z(k, hi))) return hi;
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mean_one_minus_z(k, mid) > target) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

void asg_moments(double alpha, double beta, double* ex2, double* ey2) {
  // E[x^2] Z = 1/2 int cos^2 phi int_0^1 w e^(-w a) dw dphi (x^2 = w cos^2 phi).
  constexpr int kSteps = 1024;
  double zsum = 0, xsum = 0, ysum = 0;
  for (int i = 0; i < kSteps; ++i) {
    const double phi = kTwoPi * (i + 0.5) / kSteps;
    const double c = std::cos(phi), s = std::sin(phi);
    const double a = alpha * c * c + beta * s * s;
    const double m = first_moment_exp(a);
    zsum += a < 1e-12 ? 1.0 - 0.5 * a : -std::expm1(-a) / a;
    xsum += c * c * m;
    ysum += s * s * m;
  }
  *ex2 = xsum / zsum;
  *ey2 = ysum / zsum;
}

}  // namespace sphc::mixture
