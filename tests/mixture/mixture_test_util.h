// Shared helpers of the mixture tests: synthetic maps from known lobes, real maps loaded and
// downsampled by lookups.
#pragma once

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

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

// An equirect EXR read with OIIO straight into SphericalImage::equirect (its convention is
// the file's: row 0 at the top), then resampled to width x height by bilinear lookups.
inline std::optional<SphericalImage> load_equirect(const std::string& path, int width, int height) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return std::nullopt;
  const OIIO::ImageSpec& spec = in->spec();
  const int ch = std::min(spec.nchannels, 3);
  SphericalImage full = SphericalImage::equirect(spec.width, spec.height, ch);
  std::vector<float> buf(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf.data())) return std::nullopt;
  for (size_t p = 0; p < full.pixel_count(); ++p) {
    for (int c = 0; c < ch; ++c) full.pixel(p)[c] = buf[p * spec.nchannels + c];
  }
  if (width == spec.width && height == spec.height) return full;
  SphericalImage small = SphericalImage::equirect(width, height, ch);
  small.fill([&](const Vec3& d, float* out) { full.lookup(d, out); });
  return small;
}

}  // namespace sphc::mixture::testing
