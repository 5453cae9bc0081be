#include "metrics/metrics.h"

#include <cmath>

#include "core/parallel.h"
#include "metrics/pixel_cones.h"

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

// The samples of both images at one lookup, kChannels channels of pixels `stride` floats apart
// (stride = channels, or more to take kChannels = 1 channel of many): apply_taps()' sums in the
// same order and its rounding to float, with the channels innermost (independent additions
// instead of one chain per channel); kCount = 4, the usual tap count, unrolls the taps.
template <int kChannels, int kCount = 0>
void apply_taps_to_both(const float* da, const float* db, int stride, const Tap* taps, int count, float* out_a,
                        float* out_b) {
  if constexpr (kCount == 0) {
    if (count == 4) return apply_taps_to_both<kChannels, 4>(da, db, stride, taps, 4, out_a, out_b);
  }
  double va[kChannels] = {}, vb[kChannels] = {};
  for (int t = 0; t < (kCount > 0 ? kCount : count); ++t) {
    const double w = taps[t].weight;
    const size_t at = static_cast<size_t>(taps[t].index) * stride;
    for (int c = 0; c < kChannels; ++c) {
      va[c] += w * da[at + c];
      vb[c] += w * db[at + c];
    }
  }
  for (int c = 0; c < kChannels; ++c) {
    out_a[c] = static_cast<float>(va[c]);
    out_b[c] = static_cast<float>(vb[c]);
  }
}

// Adds the SSIM of one pixel in each of kChannels channels (Wang's Eqs. 13-16 with the survey's
// constants), channel by channel, to *sum, from the samples fa, fb of the pattern's directions,
// `stride` floats apart: the sums over directions in order, all channels at once.
template <int kChannels>
void add_ssim_of_samples(const float* fa, const float* fb, int stride, const std::vector<double>& weights,
                         double weight_sum, const SsimParameters& params, double* sum) {
  const int k = static_cast<int>(weights.size());
  double mu_a[kChannels] = {}, mu_b[kChannels] = {};
  for (int i = 0; i < k; ++i) {
    for (int c = 0; c < kChannels; ++c) {
      mu_a[c] += weights[i] * fa[i * stride + c];
      mu_b[c] += weights[i] * fb[i * stride + c];
    }
  }
  for (int c = 0; c < kChannels; ++c) {
    mu_a[c] /= weight_sum;
    mu_b[c] /= weight_sum;
  }
  double var_a[kChannels] = {}, var_b[kChannels] = {}, cov[kChannels] = {};
  for (int i = 0; i < k; ++i) {
    for (int c = 0; c < kChannels; ++c) {
      const double da = fa[i * stride + c] - mu_a[c], db = fb[i * stride + c] - mu_b[c];
      var_a[c] += weights[i] * da * da;
      var_b[c] += weights[i] * db * db;
      cov[c] += weights[i] * da * db;
    }
  }
  for (int c = 0; c < kChannels; ++c) {
    var_a[c] /= weight_sum;
    var_b[c] /= weight_sum;
    cov[c] /= weight_sum;
    *sum += ((2 * mu_a[c] * mu_b[c] + params.c1) * (2 * cov[c] + params.c2)) /
            ((mu_a[c] * mu_a[c] + mu_b[c] * mu_b[c] + params.c1) * (var_a[c] + var_b[c] + params.c2));
  }
}

// The sums of compare_images() over pixels [begin, end); kChannels = 0: the channel count is
// known at run time only.
template <int kChannels>
Sums sums_over(const SphericalImage& reference, const SphericalImage& test, Domain domain, const SsimPattern& pattern,
               const PixelCones& cones, const SsimParameters& params, size_t begin, size_t end) {
  const int channels = kChannels > 0 ? kChannels : reference.channels();
  const int k = cones.directions();
  double weight_sum = 0;
  for (double w : pattern.weights) weight_sum += w;
  PixelCones::Lookups lookups = cones.lookups();
  std::vector<float> fa(static_cast<size_t>(k) * channels), fb(static_cast<size_t>(k) * channels);
  const float* da = reference.data().data();
  const float* db = test.data().data();
  Sums s;
  for (size_t p = begin; p < end; ++p) {
    const Vec3 centre = cones.centre(p);
    if (!in_domain(domain, centre)) continue;
    const double omega = cones.solid_angle(p);
    const float* a = reference.pixel(p);
    const float* b = test.pixel(p);
    double sq = 0;
    for (int c = 0; c < channels; ++c) sq += (double(a[c]) - b[c]) * (double(a[c]) - b[c]);
    s.sq += sq;
    s.sq_sa += sq * omega;
    s.sa += omega;
    ++s.count;

    // Same layout, same interpolation: one set of taps serves both images.
    cones.around(p, centre, lookups);
    for (int i = 0; i < k; ++i) {
      const Tap* t = &lookups.taps[4 * static_cast<size_t>(i)];
      const int count = lookups.counts[i];
      float* out_a = &fa[static_cast<size_t>(i) * channels];
      float* out_b = &fb[static_cast<size_t>(i) * channels];
      if constexpr (kChannels > 0) {
        apply_taps_to_both<kChannels>(da, db, channels, t, count, out_a, out_b);
      } else {
        for (int c = 0; c < channels; ++c) {
          apply_taps_to_both<1>(da + c, db + c, channels, t, count, out_a + c, out_b + c);
        }
      }
    }
    if constexpr (kChannels > 0) {
      add_ssim_of_samples<kChannels>(fa.data(), fb.data(), channels, pattern.weights, weight_sum, params, &s.ssim);
    } else {
      for (int c = 0; c < channels; ++c) {
        add_ssim_of_samples<1>(fa.data() + c, fb.data() + c, channels, pattern.weights, weight_sum, params, &s.ssim);
      }
    }
  }
  return s;
}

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
  const PixelCones cones(reference, pattern.directions);
  const Sums total = parallel_reduce(
      reference.pixel_count(), 4096, threads, Sums{},
      [&](size_t begin, size_t end) {
        switch (channels) {
          case 1: return sums_over<1>(reference, test, domain, pattern, cones, params, begin, end);
          case 2: return sums_over<2>(reference, test, domain, pattern, cones, params, begin, end);
          case 3: return sums_over<3>(reference, test, domain, pattern, cones, params, begin, end);
          case 4: return sums_over<4>(reference, test, domain, pattern, cones, params, begin, end);
          default: return sums_over<0>(reference, test, domain, pattern, cones, params, begin, end);
        }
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
