#include "metrics/metrics.h"

#include <cmath>

#include "core/parallel.h"

namespace sphc {

SsimPattern ssim_pattern(const SsimParameters& p) {
  SsimPattern pattern;
  const double half_angle = 0.5 * p.cone_opening_deg * kPi / 180.0;
  const double cos_max = std::cos(half_angle);
  const double golden = (1.0 + std::sqrt(5.0)) / 2.0;
  for (int i = 0; i < p.directions; ++i) {
    // Uniform in solid angle over the cap: z uniform in [cos_max, 1].
    const double z = 1.0 - (1.0 - cos_max) * (i + 0.5) / p.directions;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = kTwoPi * std::fmod(golden * i, 1.0);
    const Vec3 d(r * std::cos(phi), r * std::sin(phi), z);
    pattern.directions.push_back(d);
    const double angle = angle_between(d, Vec3(0, 0, 1));
    pattern.weights.push_back(std::exp(-(p.c3 * angle) * (p.c3 * angle)));
  }
  return pattern;
}

namespace {

struct Sums {
  double sq = 0, sq_sa = 0, sa = 0, ssim = 0;
  size_t count = 0;
};

}  // namespace

Result<Metrics> compare_images(const SphericalImage& reference, const SphericalImage& test, Domain domain,
                               int threads, const SsimParameters& params) {
  if (!same_layout(reference, test)) {
    return Status::Invalid("images differ in layout, size or channel count (" + std::to_string(reference.width()) +
                           "x" + std::to_string(reference.height()) + "x" + std::to_string(reference.channels()) +
                           " vs " + std::to_string(test.width()) + "x" + std::to_string(test.height()) + "x" +
                           std::to_string(test.channels()) + ")");
  }
  const int channels = reference.channels();
  const SsimPattern pattern = ssim_pattern(params);
  const int k = static_cast<int>(pattern.directions.size());
  double weight_sum = 0;
  for (double w : pattern.weights) weight_sum += w;

  const Sums total = parallel_reduce(
      reference.pixel_count(), 4096, threads, Sums{},
      [&](size_t begin, size_t end) {
        Sums s;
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
            const Vec3 o = frame.to_world(pattern.directions[i]);
            // Same layout, same interpolation: one set of taps serves both images.
            Tap taps[4];
            const int count = reference.lookup_taps(o, taps);
            reference.apply_taps(taps, count, &fa[static_cast<size_t>(i) * channels]);
            test.apply_taps(taps, count, &fb[static_cast<size_t>(i) * channels]);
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
      [](Sums a, const Sums& b) {
        a.sq += b.sq;
        a.sq_sa += b.sq_sa;
        a.sa += b.sa;
        a.ssim += b.ssim;
        a.count += b.count;
        return a;
      });
  if (total.count == 0) return Status::Invalid("no pixel of the image lies in the " + std::string(to_string(domain)));
  Metrics m;
  m.rmse = std::sqrt(total.sq / (static_cast<double>(total.count) * channels));
  m.rmse_sa = std::sqrt(total.sq_sa / (total.sa * channels));
  m.ssim = total.ssim / (static_cast<double>(total.count) * channels);
  return m;
}

}  // namespace sphc
