#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "codec/codec.h"
#include "wavelet/haar_split.h"
#include "wavelet/icosahedron.h"
#include "wavelet_test_util.h"

namespace sphc {
using namespace wavelet_test;

TEST_CASE("haar split: orthonormal for unequal areas, the survey's H for equal ones", "[wavelet]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const std::array<double, 4> a = {u(rng), u(rng), u(rng), u(rng)};
    const HaarSplit h = haar_split(a);
    for (int r = 0; r < 4; ++r) {
      for (int s = 0; s < 4; ++s) {
        double dot = 0;
        for (int c = 0; c < 4; ++c) dot += h.orthonormal[r][c] * h.orthonormal[s][c];
        CHECK(dot == Approx(r == s ? 1.0 : 0.0).margin(1e-12));
      }
    }
    // Synthesis inverts analysis on child means: mean_c = parent mean + sum_k G[k][c] delta_k.
    std::array<double, 4> m = {u(rng), u(rng), u(rng), u(rng)};
    const double total = a[0] + a[1] + a[2] + a[3];
    double parent = 0;
    for (int c = 0; c < 4; ++c) parent += a[c] * m[c] / total;
    double delta[3] = {};
    for (int k = 0; k < 3; ++k) for (int c = 0; c < 4; ++c) delta[k] += h.analysis[k][c] * m[c];
    double energy = 0, l2 = 0;
    for (int c = 0; c < 4; ++c) {
      double back = parent;
      for (int k = 0; k < 3; ++k) back += h.synthesis[k][c] * delta[k];
      CHECK(back == Approx(m[c]).epsilon(1e-12));
      l2 += a[c] * (m[c] - parent) * (m[c] - parent);
    }
    for (double d : delta) energy += total * d * d;
    CHECK(energy == Approx(l2).epsilon(1e-10));  // Parseval with mean-normalized deltas
  }
  const HaarSplit equal = haar_split({1, 1, 1, 1});
  const double r2 = std::sqrt(2.0) / 2;
  const double survey_h[4][4] = {{0.5, 0.5, 0.5, 0.5}, {0.5, 0.5, -0.5, -0.5}, {r2, -r2, 0, 0}, {0, 0, r2, -r2}};
  for (int r = 0; r < 4; ++r) for (int c = 0; c < 4; ++c) CHECK(equal.orthonormal[r][c] == Approx(survey_h[r][c]).margin(1e-15));
}

namespace {
// A function constant on every level-3 cell: Haar with all coefficients must reproduce it.
float cell_value(const Vec3& d, int levels) {
  icosahedron::FaceCoord fc = icosahedron::locate(d);
  uint32_t k = static_cast<uint32_t>(fc.face);
  for (int l = 0; l < levels; ++l) k = 4 * k + static_cast<uint32_t>(icosahedron::descend(fc.bary));
  return static_cast<float>(std::sin(k * 12.9898) * 43.758 - 10.0);  // includes negative values
}
}  // namespace

TEST_CASE("haar: all coefficients reconstruct a piecewise-constant function exactly", "[wavelet]") {
  const SphericalImage image = synthetic_equirect(128, 2, [](const Vec3& d, float* out) {
    out[0] = cell_value(d, 3);
    out[1] = 5.0f;
  });
  const Target target(image, Domain::kSphere);
  auto model = fit_model("haar:levels=3", target, 0);
  double worst = 0;
  for (size_t s = 0; s < target.size(); ++s) {
    float v[2];
    model->eval(target.direction(s), v);
    worst = std::max({worst, std::abs(v[0] - target.value(s)[0]) / 50.0, std::abs(v[1] - 5.0) / 5.0});
  }
  CHECK(worst < 2e-6);
}

TEST_CASE("haar: the fit is deterministic across thread counts", "[wavelet]") {
  const SphericalImage image = synthetic_equirect(64, 3, [](const Vec3& d, float* out) {
    for (int c = 0; c < 3; ++c) out[c] = static_cast<float>(std::exp(10 * (d.z - 1)) + 0.1 * c + d.x);
  });
  const Target target(image, Domain::kSphere);
  auto a = make_model("haar", 3, 1500, Precision::kF16), b = make_model("haar", 3, 1500, Precision::kF16);
  FitOptions one, four;
  four.threads = 4;
  REQUIRE(a->fit(target, one, nullptr).ok());
  REQUIRE(b->fit(target, four, nullptr).ok());
  CHECK(encode_blob(*a) == encode_blob(*b));
}
}  // namespace sphc
