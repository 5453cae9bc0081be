#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/point_sets.h"
#include "wavelet/lifting.h"
#include "wavelet_test_util.h"

namespace sphc {
using namespace wavelet_test;

TEST_CASE("lifting: perfect reconstruction and unit DC gain for every basis", "[wavelet]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-5, 5);
  for (WaveletBasis basis : {WaveletBasis::kHaar, WaveletBasis::kCdf53, WaveletBasis::kCdf97}) {
    INFO(to_string(basis));
    for (int n : {2, 4, 32}) {
      std::vector<double> x(static_cast<size_t>(n) * n), original;
      for (double& v : x) v = u(rng);
      original = x;
      const int levels = static_cast<int>(std::log2(n));
      forward_2d(basis, x.data(), n, levels);
      inverse_2d(basis, x.data(), n, levels);
      for (size_t i = 0; i < x.size(); ++i) CHECK(x[i] == Approx(original[i]).margin(1e-10));
      // A constant is one coarse coefficient equal to it; every detail vanishes.
      std::fill(x.begin(), x.end(), 2.5);
      forward_2d(basis, x.data(), n, levels);
      CHECK(x[0] == Approx(2.5).epsilon(1e-12));
      for (size_t i = 1; i < x.size(); ++i) CHECK(x[i] == Approx(0).margin(1e-10));
    }
    // Odd lengths too (symmetric extension), 1D.
    std::vector<double> y(7), scratch;
    for (double& v : y) v = u(rng);
    const auto copy = y;
    forward_1d(basis, y.data(), 7, 1, scratch);
    inverse_1d(basis, y.data(), 7, 1, scratch);
    for (size_t i = 0; i < y.size(); ++i) CHECK(y[i] == Approx(copy[i]).margin(1e-12));
  }
}

TEST_CASE("wavelet2d: all coefficients reproduce the mapping's grid for every map and basis", "[wavelet]") {
  const SphericalImage image = synthetic_equirect(64, 3, [](const Vec3& d, float* out) {
    for (int c = 0; c < 3; ++c) out[c] = static_cast<float>(std::exp(6 * (d.x - 1)) * (c + 1) - 0.2 * d.z);
  });
  const Target target(image, Domain::kSphere);
  const std::vector<std::pair<std::string, std::string>> maps = {
      {"octa", "octa:size=16"}, {"cube", "cube:size=8"}, {"healpix", "healpix:nside=8"}};
  for (const auto& [map, grid_spec] : maps) {
    auto grid = fit_model(grid_spec + ",fit=area", target, 0);
    for (const char* basis : {"haar", "cdf53", "cdf97"}) {
      const std::string size = map == "octa" ? "16" : "8";
      auto model = fit_model("wavelet2d:map=" + map + ",basis=" + basis + ",size=" + size, target, 0);
      double worst = 0;
      for (const Vec3& d : golden_ratio_points(300)) {
        float a[3], b[3];
        grid->eval(d, a);
        model->eval(d, b);
        for (int c = 0; c < 3; ++c) worst = std::max(worst, static_cast<double>(std::abs(a[c] - b[c])));
      }
      INFO(map << " " << basis);
      CHECK(worst < 1e-5);
    }
  }
}
}  // namespace sphc
