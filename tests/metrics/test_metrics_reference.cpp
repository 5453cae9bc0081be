// compare_images() against the straightforward implementation it replaced (kept here as the
// reference): per pixel, Frame::around, and per SSIM direction to_world, lookup_taps and
// apply_taps. rmse and rmse_sa must be equal, ssim equal up to rounding; also the pieces:
// PixelCones' lookups and rational_atan2.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <random>
#include <string>

#include "core/parallel.h"
#include "image/downsample.h"
#include "image/io.h"
#include "image/spherical_image.h"
#include "metrics/pixel_cones.h"
#include "metrics/metrics.h"
#include "metrics/rational_atan2.h"
#include "sample_maps.h"

using namespace sphc;

namespace {

// compare_images() as it was (lib/metrics/metrics.cpp before PixelCones), chunked the same way.
struct ReferenceSums {
  double sq = 0, sq_sa = 0, sa = 0, ssim = 0;
  size_t count = 0;
};

Metrics reference_metrics(const SphericalImage& reference, const SphericalImage& test, Domain domain) {
  const SsimParameters params;
  const int channels = reference.channels();
  const SsimPattern pattern = ssim_pattern(params);
  const int k = static_cast<int>(pattern.directions.size());
  double weight_sum = 0;
  for (double w : pattern.weights) weight_sum += w;
  const ReferenceSums total = parallel_reduce(
      reference.pixel_count(), 4096, 2, ReferenceSums{},
      [&](size_t begin, size_t end) {
        ReferenceSums s;
        std::vector<float> fa(static_cast<size_t>(k) * channels), fb(static_cast<size_t>(k) * channels);
        for (size_t p = begin; p < end; ++p) {
          const Vec3 centre = reference.pixel_direction(p);
          if (!in_domain(domain, centre)) continue;
          const double omega = reference.pixel_solid_angle(p);
          const float* a = reference.pixel(p);
          const float* b = test.pixel(p);
          double sq = 0;
          for (int c = 0; c < channels; ++c) sq += (double(a[c]) - b[c]) * (double(a[c]) - b[c]);
          s.sq += sq;
          s.sq_sa += sq * omega;
          s.sa += omega;
          ++s.count;
          const Frame frame = Frame::around(centre);
          for (int i = 0; i < k; ++i) {
            Tap taps[4];
            const int n = reference.lookup_taps(frame.to_world(pattern.directions[i]), taps);
            reference.apply_taps(taps, n, &fa[static_cast<size_t>(i) * channels]);
            test.apply_taps(taps, n, &fb[static_cast<size_t>(i) * channels]);
          }
          for (int c = 0; c < channels; ++c) {
            double mu_a = 0, mu_b = 0;
            for (int i = 0; i < k; ++i) {
              mu_a += pattern.weights[i] * fa[i * channels + c];
              mu_b += pattern.weights[i] * fb[i * channels + c];
            }
            mu_a /= weight_sum;
            mu_b /= weight_sum;
            double var_a = 0, var_b = 0, cov = 0;
            for (int i = 0; i < k; ++i) {
              const double da = fa[i * channels + c] - mu_a, db = fb[i * channels + c] - mu_b;
              var_a += pattern.weights[i] * da * da;
              var_b += pattern.weights[i] * db * db;
              cov += pattern.weights[i] * da * db;
            }
            var_a /= weight_sum;
            var_b /= weight_sum;
            cov /= weight_sum;
            s.ssim += ((2 * mu_a * mu_b + params.c1) * (2 * cov + params.c2)) /
                      ((mu_a * mu_a + mu_b * mu_b + params.c1) * (var_a + var_b + params.c2));
          }
        }
        return s;
      },
      [](ReferenceSums a, const ReferenceSums& b) {
        a.sq += b.sq;
        a.sq_sa += b.sq_sa;
        a.sa += b.sa;
        a.ssim += b.ssim;
        a.count += b.count;
        return a;
      });
  Metrics m;
  m.rmse = std::sqrt(total.sq / (static_cast<double>(total.count) * channels));
  m.rmse_sa = std::sqrt(total.sq_sa / (total.sa * channels));
  m.ssim = total.ssim / (static_cast<double>(total.count) * channels);
  return m;
}

// A decoded-blob stand-in: each value scaled by a smooth factor and by per-pixel noise, plus
// noise of 0.1 (visible to the SSIM's constants on LDR values too), so both the luminance and
// the structure terms see a difference.
SphericalImage perturbed(const SphericalImage& reference, uint64_t seed) {
  SphericalImage out = reference;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> noise(-0.1f, 0.1f);
  for (size_t p = 0; p < out.pixel_count(); ++p) {
    const Vec3 d = out.pixel_direction(p);
    const float smooth = static_cast<float>(1.0 + 0.2 * d.x * d.z);
    for (int c = 0; c < out.channels(); ++c) {
      float& v = out.pixel(p)[c];
      v = v * smooth * (1.0f + noise(rng)) + noise(rng);
    }
  }
  return out;
}

// Texture at and below the SSIM window's scale, on smooth content: every lookup's position
// matters.
SphericalImage textured(SphericalImage image, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (size_t p = 0; p < image.pixel_count(); ++p) {
    const Vec3 d = image.pixel_direction(p);
    for (int c = 0; c < image.channels(); ++c) image.pixel(p)[c] = static_cast<float>(0.5 + 0.3 * d.z * (c + 1)) + u(rng);
  }
  return image;
}

void check_agreement(const SphericalImage& reference, const SphericalImage& test, Domain domain) {
  const Metrics expected = reference_metrics(reference, test, domain);
  for (int threads : {1, 2}) {
    const auto m = compare_images(reference, test, domain, threads);
    REQUIRE(m.ok());
    const double ssim_relative = std::abs(m->ssim - expected.ssim) / std::abs(expected.ssim);
    INFO("threads " << threads << ": rmse " << m->rmse << " (reference " << expected.rmse << "), ssim "
                    << std::setprecision(17) << m->ssim << " (reference " << expected.ssim
                    << ", relative difference " << ssim_relative << ")");
    CHECK(m->rmse == expected.rmse);
    CHECK(m->rmse_sa == expected.rmse_sa);
    CHECK(ssim_relative <= 1e-9);
    CHECK(m->ssim < 0.99);  // the perturbation is seen: the comparison is not between 1 and 1
  }
}

SphericalImage read_sample(const std::string& relative) {
  auto read = read_spherical_image(testing::sample_path(relative), {});
  REQUIRE(read.ok());
  return std::move(read->image);
}

// Distance in units in the last place between two finite doubles of the same sign.
double ulps_between(double a, double b) {
  if (a == b) return 0;
  if (std::signbit(a) != std::signbit(b)) return std::numeric_limits<double>::infinity();
  int64_t ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  return static_cast<double>(ia > ib ? ia - ib : ib - ia);
}

}  // namespace

TEST_CASE("metrics agree with the reference implementation on a real equirect, poles and wrap included",
          "[metrics]") {
  // 512 x 256: the first and last rows' SSIM cones (1 degree) reach over the pole (0.35 degree
  // away), the first and last columns' over the wrap.
  const SphericalImage reference = read_sample("equirect-pmndrs-apartment/apartment.exr");
  const SphericalImage test = perturbed(reference, 1);
  check_agreement(reference, test, Domain::kSphere);
  check_agreement(reference, test, Domain::kHemisphere);
}

TEST_CASE("metrics agree with the reference implementation on a textured odd-width equirect", "[metrics]") {
  // Odd width: half a turn past a pole is not a whole number of columns.
  const SphericalImage reference = textured(SphericalImage::equirect(721, 360, 2), 3);
  check_agreement(reference, perturbed(reference, 4), Domain::kSphere);
}

TEST_CASE("metrics agree with the reference implementation on a real cube, face edges included", "[metrics]") {
  // The sample's 512^2 faces halved (for the reference implementation's time): 0.35-degree
  // texels, so the lookups of the three texels next to every edge cross to the neighbour face.
  const auto reference = halve_resolution(read_sample("quake-redeclipse-sunsetflat"));
  REQUIRE(reference);
  REQUIRE(reference->geometry() == ImageGeometry::kCube);
  REQUIRE(reference->width() == 256);
  check_agreement(*reference, perturbed(*reference, 2), Domain::kSphere);
}

TEST_CASE("metrics agree with the reference implementation on a textured cube with small odd faces", "[metrics]") {
  // 45^2 faces: 2-degree texels, so many cones straddle an edge or a corner.
  const SphericalImage reference = textured(SphericalImage::cube(45, 4), 5);
  check_agreement(reference, perturbed(reference, 6), Domain::kSphere);
  check_agreement(reference, perturbed(reference, 6), Domain::kHemisphere);
  const SphericalImage one_channel = textured(SphericalImage::cube(45, 1), 7);
  check_agreement(one_channel, perturbed(one_channel, 8), Domain::kSphere);
  const SphericalImage five_channels = textured(SphericalImage::cube(45, 5), 9);
  check_agreement(five_channels, perturbed(five_channels, 10), Domain::kSphere);
}

TEST_CASE("PixelCones: centres and solid angles are SphericalImage's, lookups lookup_taps' up to rounding",
          "[metrics]") {
  const SsimPattern pattern = ssim_pattern({});
  // A smooth image: an equirect lookup's value then moves with its position only by the gradient.
  const auto smooth = [](const Vec3& d, float* out) { out[0] = static_cast<float>(0.5 + d.x + 0.25 * d.y * d.z); };
  for (const SphericalImage& layout : {SphericalImage::cube(40, 1), SphericalImage::equirect(1000, 500, 1)}) {
    SphericalImage image = layout;
    image.fill(smooth);
    const bool cube = image.geometry() == ImageGeometry::kCube;
    const PixelCones cones(image, pattern.directions);
    PixelCones::Lookups got = cones.lookups();
    size_t identical = 0, count = 0;
    double worst = 0;
    for (size_t p = 0; p < image.pixel_count(); p += (cube ? 1 : 7)) {
      const Vec3 centre = cones.centre(p);
      const Vec3 direct = image.pixel_direction(p);
      REQUIRE((centre.x == direct.x && centre.y == direct.y && centre.z == direct.z));
      REQUIRE(cones.solid_angle(p) == image.pixel_solid_angle(p));
      cones.around(p, centre, got);
      const Frame frame = Frame::around(centre);
      for (size_t i = 0; i < pattern.directions.size(); ++i) {
        Tap expected[4];
        const int n = image.lookup_taps(frame.to_world(pattern.directions[i]), expected);
        bool same = n == got.counts[i];
        double value = 0, expected_value = 0;
        for (int t = 0; t < n; ++t) expected_value += expected[t].weight * image.data()[expected[t].index];
        for (int t = 0; t < got.counts[i]; ++t) {
          const Tap& tap = got.taps[4 * i + static_cast<size_t>(t)];
          value += tap.weight * image.data()[tap.index];
          same = same && t < n && tap.index == expected[t].index && tap.weight == expected[t].weight;
        }
        identical += same ? 1 : 0;
        ++count;
        worst = std::max(worst, std::abs(value - expected_value));
      }
    }
    INFO((cube ? "cube" : "equirect") << ": " << identical << " of " << count
                                      << " lookups with identical taps, largest value difference " << worst);
    if (cube) {
      CHECK(identical == count);
    } else {
      CHECK(worst <= 1e-13);
    }
  }
}

TEST_CASE("Frame::around turns the SSIM pattern under rotations about z, so columns cannot share lookups",
          "[metrics]") {
  // The reason PixelCones looks up every pixel's cone afresh (pixel_cones.h): the pattern around
  // the next column's centre R c is not the pattern around c rotated by R, but the rotation of
  // the pattern turned by R^-1 (c.z > 0) or R (c.z < 0) in the local frame.
  const double column = kTwoPi / 64;
  const auto rotate = [](double a, const Vec3& v) {
    return Vec3(std::cos(a) * v.x - std::sin(a) * v.y, std::sin(a) * v.x + std::cos(a) * v.y, v.z);
  };
  for (const Vec3& l : ssim_pattern({}).directions) {
    for (double theta : {0.7, 2.2}) {
      const Vec3 c = from_spherical(theta, 0.4);
      const Vec3 next = Frame::around(rotate(column, c)).to_world(l);
      const Vec3 shifted = rotate(column, Frame::around(c).to_world(l));
      const double turn = theta < kPi / 2 ? -column : column;
      const Vec3 turned = rotate(column, Frame::around(c).to_world(rotate(turn, l)));
      const double radius = std::hypot(l.x, l.y);  // the pattern point's distance from the axis
      INFO("theta " << theta << ", l = (" << l.x << ", " << l.y << ", " << l.z << ")");
      CHECK(length(next - turned) < 1e-15);
      if (radius > 1e-3) CHECK(length(next - shifted) > 0.5 * column * radius);
    }
  }
}

TEST_CASE("rational_atan2 is within 2 ulp of std::atan2, with its signs and zeros", "[metrics]") {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> exponent(-30, 30);
  double worst = 0;
  auto check = [&](double y, double x) {
    const double expected = std::atan2(y, x), got = rational_atan2(y, x);
    const double ulps = ulps_between(got, expected);
    if (ulps > worst) worst = ulps;
    if (!(ulps <= 2)) FAIL_CHECK("atan2(" << y << ", " << x << ") = " << expected << ", rational " << got);
  };
  for (int i = 0; i < 1000000; ++i) check(g(rng), g(rng));
  for (int i = 0; i < 100000; ++i) check(g(rng) * std::pow(10.0, exponent(rng)), g(rng) * std::pow(10.0, exponent(rng)));
  // Ratios at the reduction's thresholds, 0.66 and tan(3 pi / 8), and near 1 (pi / 4).
  for (double ratio : {0.66, 2.414213562373095, 1.0}) {
    for (int i = -1000; i <= 1000; ++i) {
      const double r = ratio * (1 + i * 1e-15);
      for (double sy : {1.0, -1.0}) {
        for (double sx : {1.0, -1.0}) check(sy * r, sx * 1.0);
      }
    }
  }
  for (double zero : {0.0, -0.0}) {
    for (double x : {1.0, -1.0, 0.0, -0.0}) {
      INFO("atan2(" << zero << ", " << x << ")");
      const double expected = std::atan2(zero, x), got = rational_atan2(zero, x);
      CHECK(got == expected);
      CHECK(std::signbit(got) == std::signbit(expected));
    }
    CHECK(rational_atan2(1.0, zero) == std::atan2(1.0, zero));
    CHECK(rational_atan2(-1.0, zero) == std::atan2(-1.0, zero));
  }
  INFO("largest difference " << worst << " ulp");
  CHECK(worst <= 2);
}
