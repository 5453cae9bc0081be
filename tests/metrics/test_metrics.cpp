// metrics/metrics.h: rmse, rmse_sa and the spherical SSIM of survey Sec. 2.2.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "image/spherical_image.h"
#include "metrics/metrics.h"

using namespace sphc;

namespace {

double smooth(const Vec3& d) { return 0.5 + 0.3 * d.x - 0.2 * d.y * d.z + 0.1 * d.z; }

SphericalImage filled_cube(int n, int channels, const std::function<double(const Vec3&, int)>& f) {
  SphericalImage img = SphericalImage::cube(n, channels);
  img.fill([&](const Vec3& d, float* out) {
    for (int c = 0; c < channels; ++c) out[c] = static_cast<float>(f(d, c));
  });
  return img;
}

SphericalImage filled_equirect(int w, int h, int channels, const std::function<double(const Vec3&, int)>& f) {
  SphericalImage img = SphericalImage::equirect(w, h, channels);
  img.fill([&](const Vec3& d, float* out) {
    for (int c = 0; c < channels; ++c) out[c] = static_cast<float>(f(d, c));
  });
  return img;
}

// Per-pixel uniform noise in [0, 1): structure at the scale of the SSIM window.
SphericalImage noise_equirect(int w, int h, uint64_t seed) {
  SphericalImage img = SphericalImage::equirect(w, h, 1);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& v : img.data()) v = u(rng);
  return img;
}

}  // namespace

TEST_CASE("metrics: identical images give rmse 0 and ssim 1", "[metrics]") {
  for (Domain domain : {Domain::kSphere, Domain::kHemisphere}) {
    const auto cube = filled_cube(8, 3, [](const Vec3& d, int c) { return smooth(d) * (c + 1); });
    auto m = compare_images(cube, cube, domain);
    REQUIRE(m.ok());
    CHECK(m->rmse == 0.0);
    CHECK(m->rmse_sa == 0.0);
    CHECK(m->ssim == Approx(1.0).margin(1e-12));
    const auto eq = noise_equirect(64, 32, 3);
    auto m2 = compare_images(eq, eq, domain);
    REQUIRE(m2.ok());
    CHECK(m2->rmse == 0.0);
    CHECK(m2->ssim == Approx(1.0).margin(1e-12));
  }
}

TEST_CASE("metrics: a constant offset delta gives rmse = rmse_sa = delta", "[metrics]") {
  // Dyadic values and offset: every difference and square is exact, so rmse is delta exactly.
  const double delta = 0.25;
  auto base = filled_cube(6, 2, [](const Vec3& d, int c) { return std::round(8 * smooth(d)) / 8 + c; });
  auto shifted = base;
  for (float& v : shifted.data()) v += static_cast<float>(delta);
  for (Domain domain : {Domain::kSphere, Domain::kHemisphere}) {
    auto m = compare_images(base, shifted, domain);
    REQUIRE(m.ok());
    CHECK(m->rmse == delta);
    CHECK(m->rmse_sa == Approx(delta).epsilon(1e-14));
    CHECK(m->ssim < 1.0);  // the luminance term sees the offset
  }
  auto eq = filled_equirect(32, 16, 1, [](const Vec3& d, int) { return std::round(8 * smooth(d)) / 8; });
  auto eq_shifted = eq;
  for (float& v : eq_shifted.data()) v -= static_cast<float>(delta);
  auto m = compare_images(eq, eq_shifted, Domain::kSphere);
  REQUIRE(m.ok());
  CHECK(m->rmse == delta);
  CHECK(m->rmse_sa == Approx(delta).epsilon(1e-14));
}

TEST_CASE("metrics: rmse matches a hand computation on a 1x1 cube", "[metrics]") {
  // Six texels, two channels; texel f differs by (f, -2f) / 8. Sum of squares: 5/64 * sum f^2
  // = 5 * 55 / 64; mean over 12 values; every face has the same solid angle, so rmse_sa = rmse.
  SphericalImage a = SphericalImage::cube(1, 2), b = SphericalImage::cube(1, 2);
  for (int f = 0; f < 6; ++f) {
    a.pixel(f)[0] = 1.0f;
    a.pixel(f)[1] = 2.0f;
    b.pixel(f)[0] = 1.0f + f / 8.0f;
    b.pixel(f)[1] = 2.0f - 2.0f * f / 8.0f;
  }
  auto m = compare_images(a, b, Domain::kSphere);
  REQUIRE(m.ok());
  const double expected = std::sqrt(5.0 * 55.0 / 64.0 / 12.0);
  CHECK(m->rmse == Approx(expected).epsilon(1e-15));
  CHECK(m->rmse_sa == Approx(expected).epsilon(1e-14));
  // The hemisphere keeps the texels whose centres have z >= 0: +-x, +-y (z = 0) and +z, not -z.
  auto hemi = compare_images(a, b, Domain::kHemisphere);
  REQUIRE(hemi.ok());
  const double hemi_expected = std::sqrt(5.0 * (55.0 - 16.0) / 64.0 / 10.0);  // face 4 (-z) left out
  CHECK(hemi->rmse == Approx(hemi_expected).epsilon(1e-15));
}

TEST_CASE("metrics: rmse_sa is independent of the layout, plain rmse is not", "[metrics]") {
  // The perturbation 0.2 z^6 sits at the poles, where an equirect has many small pixels and a
  // cube few large ones. Its L2 norm over the sphere: 0.2 sqrt(int z^12 / 4 pi) = 0.2 / sqrt(13).
  const auto f = [](const Vec3& d, int) { return smooth(d); };
  const auto g = [](const Vec3& d, int) { return smooth(d) + 0.2 * std::pow(d.z, 6); };
  const double truth = 0.2 / std::sqrt(13.0);
  auto eq = compare_images(filled_equirect(256, 128, 1, f), filled_equirect(256, 128, 1, g), Domain::kSphere);
  auto cube = compare_images(filled_cube(48, 1, f), filled_cube(48, 1, g), Domain::kSphere);
  REQUIRE(eq.ok());
  REQUIRE(cube.ok());
  INFO("equirect rmse " << eq->rmse << " rmse_sa " << eq->rmse_sa << "; cube rmse " << cube->rmse << " rmse_sa "
                        << cube->rmse_sa << "; truth " << truth);
  CHECK(eq->rmse_sa == Approx(truth).epsilon(0.01));
  CHECK(cube->rmse_sa == Approx(truth).epsilon(0.01));
  CHECK(eq->rmse_sa == Approx(cube->rmse_sa).epsilon(0.01));
  // Plain rmse over-weights the poles on the equirect: 0.2 sqrt(mean over theta of cos^12).
  CHECK(eq->rmse == Approx(0.2 * std::sqrt(231.0 / 1024.0)).epsilon(0.01));
  CHECK(eq->rmse > 1.5 * cube->rmse);
}

TEST_CASE("metrics: the SSIM pattern is 32 directions within 1 degree, Gaussian weights", "[metrics]") {
  const SsimParameters p;
  CHECK(p.directions == 32);
  CHECK(p.c1 == 0.02);
  CHECK(p.c2 == 0.018);
  CHECK(p.c3 == 100.0);
  const SsimPattern pattern = ssim_pattern(p);
  REQUIRE(pattern.directions.size() == 32);
  REQUIRE(pattern.weights.size() == 32);
  const double one_degree = kPi / 180.0;
  double max_angle = 0, mean_z = 0;
  for (size_t i = 0; i < 32; ++i) {
    const Vec3& d = pattern.directions[i];
    CHECK(std::abs(length(d) - 1) < 1e-15);
    const double angle = angle_between(d, {0, 0, 1});
    CHECK(angle <= one_degree * (1 + 1e-12));
    max_angle = std::max(max_angle, angle);
    CHECK(pattern.weights[i] == Approx(std::exp(-(100 * angle) * (100 * angle))).epsilon(1e-14));
    mean_z += d.z / 32;
  }
  CHECK(max_angle > 0.95 * one_degree);  // the pattern fills the cone
  // Uniform in solid angle over the cap: mean z is the middle of [cos 1 deg, 1].
  CHECK(mean_z == Approx((1 + std::cos(one_degree)) / 2).epsilon(1e-12));
  // Azimuths spread all around: the centroid lies near the axis.
  Vec3 centroid;
  for (const Vec3& d : pattern.directions) centroid += d / 32;
  CHECK(std::hypot(centroid.x, centroid.y) < 0.1 * std::sin(one_degree));
}

TEST_CASE("metrics: SSIM drops for noise and for blur, more for more", "[metrics]") {
  // 1-degree pixels of smooth content plus fine texture, seen through the 1-degree SSIM window.
  const int w = 360, h = 180;
  const auto ref = noise_equirect(w, h, 11);
  auto noisy = [&](float amplitude) {
    auto img = ref;
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (float& v : img.data()) v += amplitude * u(rng);
    return img;
  };
  auto blurred = [&](int radius) {
    SphericalImage img = ref;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        double s = 0;
        int count = 0;
        for (int dj = -radius; dj <= radius; ++dj) {
          for (int di = -radius; di <= radius; ++di) {
            const int jj = std::clamp(j + dj, 0, h - 1), ii = ((i + di) % w + w) % w;
            s += ref.pixel(static_cast<size_t>(jj) * w + ii)[0];
            ++count;
          }
        }
        img.pixel(static_cast<size_t>(j) * w + i)[0] = static_cast<float>(s / count);
      }
    }
    return img;
  };
  auto ssim = [&](const SphericalImage& test) {
    auto m = compare_images(ref, test, Domain::kSphere, 2);
    REQUIRE(m.ok());
    return m->ssim;
  };
  const double weak_noise = ssim(noisy(0.1f)), strong_noise = ssim(noisy(0.4f));
  const double weak_blur = ssim(blurred(1)), strong_blur = ssim(blurred(2));
  INFO("noise 0.1: " << weak_noise << ", noise 0.4: " << strong_noise << ", blur 1: " << weak_blur
                     << ", blur 2: " << strong_blur);
  CHECK(weak_noise < 0.99);
  CHECK(strong_noise < weak_noise);
  CHECK(weak_blur < 0.99);
  CHECK(strong_blur < weak_blur);
  CHECK(strong_noise > 0.0);
}

TEST_CASE("metrics: the hemisphere domain only sees z >= 0", "[metrics]") {
  const auto f = [](const Vec3& d, int) { return smooth(d); };
  const auto base = filled_cube(16, 1, f);
  // Differences far below the horizon: invisible on the hemisphere, even to SSIM's window.
  auto below = base;
  for (size_t p = 0; p < below.pixel_count(); ++p) {
    if (below.pixel_direction(p).z < -0.1) below.pixel(p)[0] += 1.0f;
  }
  auto hemi = compare_images(base, below, Domain::kHemisphere);
  auto sphere = compare_images(base, below, Domain::kSphere);
  REQUIRE(hemi.ok());
  REQUIRE(sphere.ok());
  CHECK(hemi->rmse == 0.0);
  CHECK(hemi->rmse_sa == 0.0);
  CHECK(hemi->ssim == Approx(1.0).margin(1e-12));
  CHECK(sphere->rmse > 0.5);
  CHECK(sphere->ssim < 1.0);
  // Differences above: the hemisphere averages them over fewer samples, so it sees more.
  auto above = base;
  size_t count_above = 0, count_hemi = 0;
  for (size_t p = 0; p < above.pixel_count(); ++p) {
    const double z = above.pixel_direction(p).z;
    if (z > 0.5) {
      above.pixel(p)[0] += 0.5f;
      ++count_above;
    }
    if (z >= 0) ++count_hemi;
  }
  auto hemi2 = compare_images(base, above, Domain::kHemisphere);
  REQUIRE(hemi2.ok());
  CHECK(hemi2->rmse == Approx(0.5 * std::sqrt(double(count_above) / count_hemi)).epsilon(1e-6));
}

TEST_CASE("metrics: layouts must match", "[metrics]") {
  const auto a = SphericalImage::cube(4, 1);
  const auto b = SphericalImage::cube(4, 3);
  const auto c = SphericalImage::equirect(8, 4, 1);
  CHECK(compare_images(a, b, Domain::kSphere).status().code() == ErrorCode::kInvalidArgument);
  CHECK_THAT(compare_images(a, c, Domain::kSphere).status().message(), Catch::Contains("differ in layout"));
}

TEST_CASE("metrics do not depend on the thread count", "[metrics]") {
  const auto a = noise_equirect(96, 48, 5);
  const auto b = noise_equirect(96, 48, 6);
  auto one = compare_images(a, b, Domain::kSphere, 1);
  auto two = compare_images(a, b, Domain::kSphere, 2);
  auto four = compare_images(a, b, Domain::kSphere, 4);
  REQUIRE(one.ok());
  CHECK(one->rmse == two->rmse);
  CHECK(one->ssim == two->ssim);
  CHECK(one->rmse_sa == four->rmse_sa);
  CHECK(one->ssim == four->ssim);
}
