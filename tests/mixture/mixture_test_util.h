// Shared helpers of the mixture tests and bench/bench_mixture.cpp: synthetic maps from known
// lobes, real maps loaded with image/io.h and reduced to small test sizes.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "image/io.h"
#include "image/spherical_image.h"
#include "mixture/mixture.h"

namespace sphc::mixture::testing {

inline SphericalImage render_mixture(const Mixture& m, int width, int height) {
  SphericalImage img = SphericalImage::equirect(width, height, m.channels());
  img.fill([&](const Vec3& d, float* out) { m.eval(d, out); });
  return img;
}

inline std::string data_dir() { return std::string(SPHC_SOURCE_DIR) + "/../shared/data"; }
inline bool have_data() { return std::filesystem::exists(data_dir() + "/hdr"); }

// `small` (an empty image of the wanted layout) filled with the area average of `full`: every
// source pixel is splatted with its solid angle onto the bilinear taps of its direction in
// `small`. Unlike point lookups this keeps the energy of delta-like HDR peaks, which a
// strided or bilinear subsample would skip or amplify.
inline SphericalImage downsample_into(const SphericalImage& full, SphericalImage small) {
  const int ch = full.channels();
  std::vector<double> sum(small.pixel_count() * ch, 0.0), weight(small.pixel_count(), 0.0);
  Tap taps[kMaxTaps];
  for (size_t p = 0; p < full.pixel_count(); ++p) {
    const double a = full.pixel_solid_angle(p);
    const int count = small.lookup_taps(full.pixel_direction(p), taps);
    for (int t = 0; t < count; ++t) {
      const double w = a * taps[t].weight;
      weight[taps[t].index] += w;
      for (int c = 0; c < ch; ++c) sum[taps[t].index * ch + c] += w * full.pixel(p)[c];
    }
  }
  for (size_t q = 0; q < small.pixel_count(); ++q) {
    float tmp[4] = {0, 0, 0, 0};
    if (weight[q] > 0) {
      for (int c = 0; c < ch; ++c) small.pixel(q)[c] = static_cast<float>(sum[q * ch + c] / weight[q]);
    } else {  // finer than the source: interpolate
      full.lookup(small.pixel_direction(q), tmp);
      for (int c = 0; c < ch; ++c) small.pixel(q)[c] = tmp[c];
    }
  }
  return small;
}

// A map of ../shared/data (file or six-face folder) read with read_spherical_image and reduced
// to an equirect width x height (height = 0: a cube of face `width`). First three channels.
inline std::optional<SphericalImage> load_small(const std::string& path, int width, int height) {
  auto loaded = read_spherical_image(path);
  if (!loaded.ok()) return std::nullopt;
  const SphericalImage& full = loaded->image;
  const int ch = std::min(full.channels(), 3);
  SphericalImage src = full;
  if (full.channels() != ch) {
    src = full.geometry() == ImageGeometry::kCube ? SphericalImage::cube(full.width(), ch)
                                                  : SphericalImage::equirect(full.width(), full.height(), ch);
    for (size_t p = 0; p < src.pixel_count(); ++p) {
      for (int c = 0; c < ch; ++c) src.pixel(p)[c] = full.pixel(p)[c];
    }
  }
  SphericalImage small = height > 0 ? SphericalImage::equirect(width, height, ch) : SphericalImage::cube(width, ch);
  if (same_layout(small, src)) return src;
  return downsample_into(src, std::move(small));
}

inline std::optional<SphericalImage> load_equirect(const std::string& path, int width, int height) {
  return load_small(path, width, height);
}

}  // namespace sphc::mixture::testing
