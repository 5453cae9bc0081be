// Kernel family invariants (survey Sec. 5.1, 5.2): every D integrates to one, every G peaks
// at one, evaluation is finite at the extremes, and the Ceres Jacobians match differences.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "core/point_sets.h"
#include "mixture/ceres_fit.h"
#include "mixture/kernels.h"
#include "mixture/mixture.h"

using namespace sphc;
using namespace sphc::mixture;

namespace {

// Integral of D over the sphere in the lobe's local frame: geometric panels in t = 1 - z
// (resolving sharp lobes), 8-point Gauss-Legendre per panel, 720-step trapezoid in phi.
double integrate_density(KernelType k, double u1, double u2) {
  static const double nodes[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                                  0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double weights[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                                    0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const int phi_steps = k == KernelType::kCosAniso || is_anisotropic(k) ? 256 : 1;
  const auto shape = shape_from_u(k, u1, u2);
  const double offset = log_d_offset(k, u1, u2);
  std::vector<double> edges;
  for (int p = 0; p < 40; ++p) edges.push_back(2.0 * std::pow(10.0, -10.0 + 0.25 * p));
  edges.push_back(1.0);  // z = 0, where clamped kernels stop
  edges.push_back(2.0);
  std::sort(edges.begin(), edges.end());
  double total = 0, lo = 0;
  for (const double hi : edges) {
    for (int q = 0; q < 8; ++q) {
      const double t = 0.5 * (lo + hi) + 0.5 * (hi - lo) * nodes[q];
      const double z = 1 - t, s2 = t * (2 - t), s = std::sqrt(s2);
      double ring = 0;
      for (int j = 0; j < phi_steps; ++j) {
        const double phi = kTwoPi * (j + 0.5) / phi_steps;
        const Local l{s * std::cos(phi), s * std::sin(phi), z, s2};
        const double ld = log_d_with_offset(k, l, shape, offset);
        if (ld > -INFINITY) ring += std::exp(ld);
      }
      total += 0.5 * (hi - lo) * weights[q] * ring * kTwoPi / phi_steps;
    }
    lo = hi;
  }
  return total;
}

}  // namespace

TEST_CASE("every kernel density integrates to one and G peaks at one", "[mixture]") {
  for (KernelType k : all_kernels()) {
    for (double u1 : {0.3, 2.0, 6.0}) {
      for (double du : {0.0, 1.5}) {
        const double u2 = is_anisotropic(k) ? u1 + du : 0.0;
        if (!is_anisotropic(k) && du != 0) continue;
        const double lo = std::max(u1, min_u(k));
        INFO(to_string(k) << " u1=" << lo << " u2=" << u2);
        CHECK(integrate_density(k, lo, u2) == Approx(1.0).epsilon(2e-4));
        CHECK(eval_g(k, 0.0, 0.0, 1.0, 0.0, shape_from_u(k, lo, u2)) == Approx(1.0).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE("kernels are finite and non-negative at extreme sharpness, the horizon and the antipode", "[mixture]") {
  const std::vector<Vec3> dirs = golden_ratio_points(2000);
  for (KernelType k : all_kernels()) {
    for (double u : {min_u(k), 0.0, 10.0, kMaxU}) {
      const auto sh = shape_from_u(k, u, u);
      for (double z : {1.0, 1 - 1e-15, 0.5, 1e-12, 0.0, -1e-12, -1.0}) {
        const double s2 = std::max(0.0, 1 - z * z), x = std::sqrt(s2);
        const double g = eval_g(k, x, 0.0, z, s2, sh);
        INFO(to_string(k) << " u=" << u << " z=" << z);
        CHECK(std::isfinite(g));
        CHECK(g >= 0);
        CHECK(g <= 1 + 1e-12);
        if (is_clamped(k) && z <= 0) CHECK(g == 0);
        const double ld = log_d(k, Local{x, 0, z, s2}, u, u);
        CHECK(!std::isnan(ld));
      }
    }
  }
  // vMF at lambda = e^30 ~ 1e13 right next to the centre: exp(lambda (z - 1)) with 1 - z from s2.
  const auto sh = shape_from_u(KernelType::kVmf, 30.0, 0.0);
  const double s2 = 1e-14;
  CHECK(eval_g(KernelType::kVmf, 1e-7, 0.0, std::sqrt(1 - s2), s2, sh) == Approx(std::exp(-std::exp(30.0) * s2 / 2)).epsilon(1e-6));
  // Abel-Poisson as lambda -> 1: a peak of exactly one, not 0/0.
  CHECK(eval_g(KernelType::kAbelPoisson, 0.0, 0.0, 1.0, 0.0, shape_from_u(KernelType::kAbelPoisson, 30.0, 0.0)) == Approx(1.0));
}

TEST_CASE("the sparse E-step bound is at or above every kernel's log density", "[mixture]") {
  // log_d_bound(z) must not be below log D - offset anywhere on the circle of cosine z (EM
  // skips lobes by it), and should be close to it where the density is negligible.
  for (KernelType k : all_kernels()) {
    for (double u1 : {min_u(k), 0.5, 3.0, 8.0, 20.0}) {
      for (double du : {0.0, 2.0}) {
        const double u2 = is_anisotropic(k) ? (k == KernelType::kKent ? du - 1 : u1 + du) : 0.0;
        const auto sh = shape_from_u(k, u1, u2);
        for (int iz = 0; iz <= 400; ++iz) {
          const double z = std::cos(kPi * iz / 400.0);
          const double s2 = std::max(0.0, 1 - z * z), s = std::sqrt(s2);
          const double bound = log_d_bound(k, z, sh);
          double largest = -INFINITY;
          for (int j = 0; j < 64; ++j) {
            const double phi = kTwoPi * j / 64.0;
            const double ld = log_d_with_offset(k, Local{s * std::cos(phi), s * std::sin(phi), z, s2}, sh, 0.0);
            largest = std::max(largest, ld);
          }
          INFO(to_string(k) << " u1=" << u1 << " u2=" << u2 << " z=" << z);
          if (largest > -INFINITY) CHECK(bound >= largest - 1e-9 * (1 + std::abs(largest)));
          if (is_clamped(k) && !(z > 0)) CHECK(bound == -INFINITY);
        }
      }
    }
  }
  // Cos exponent 100 at 60 degrees: exact 100 log(1/2) = -69.3, bound 100 (1/2 - 1) = -50,
  // below the skip threshold (40) of a lobe whose peak density is not far above.
  const auto sh = shape_from_u(KernelType::kCos, std::log(100.0), 0.0);
  CHECK(log_d_bound(KernelType::kCos, 0.5, sh) == Approx(-50.0));
}

TEST_CASE("Kent normalizer agrees with the survey's Bessel series where the series converges", "[mixture]") {
  // c = 2 pi sum_j Gamma(j + 1/2) / Gamma(j + 1) beta^2j (kappa / 2)^(-2j - 1/2) I_(2j+1/2)(kappa)
  for (auto [kappa, beta] : {std::pair{2.0, 0.5}, std::pair{8.0, 3.0}, std::pair{20.0, 9.0}}) {
    double series = 0;
    for (int j = 0; j < 60; ++j) {
      series += std::tgamma(j + 0.5) / std::tgamma(j + 1.0) * std::pow(beta, 2 * j) * std::pow(kappa / 2, -2 * j - 0.5) *
                std::cyl_bessel_i(2 * j + 0.5, kappa);
    }
    CHECK(kent_log_normalizer(kappa, beta) == Approx(std::log(kTwoPi * series)).epsilon(1e-6));
  }
}

TEST_CASE("Ceres cost Jacobians match central differences for every kernel", "[mixture]") {
  FitSamples samples;
  samples.channels = 3;
  samples.directions = golden_ratio_points(24);
  for (size_t s = 0; s < samples.directions.size(); ++s) {
    samples.pixels.push_back(1.0 + 0.1 * s);
    samples.solid_angle.push_back(kFourPi / 24);
    for (int c = 0; c < 3; ++c) samples.values.push_back(0.3 * c + 0.01 * s);
  }
  for (KernelType k : all_kernels()) {
    Mixture m(k, 3);
    std::vector<Lobe> lobes = {lobe_from_axes(normalize(Vec3(0.3, 0.2, 0.9)), Vec3(1, 0, 0), std::max(1.2, min_u(k) + 0.5), 2.0),
                               lobe_from_axes(normalize(Vec3(-0.5, 0.6, -0.2)), Vec3(0, 0, 1), std::max(0.4, min_u(k) + 0.2), 0.9)};
    m.set_lobes(lobes);
    for (size_t i = 0; i < 2; ++i) {
      for (int c = 0; c < 3; ++c) m.amplitude(i, c) = 0.5 + i + 0.25 * c;
    }
    m.offset() = {0.1, -0.2, 0.05};
    INFO(to_string(k));
    CHECK(ceres_jacobian_error(m, samples, samples.size()) < 1e-6);
  }
}
