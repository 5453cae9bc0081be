#include "image/downsample.h"

namespace sphc {

std::optional<SphericalImage> halve_resolution(const SphericalImage& image) {
  const int w = image.width(), h = image.height(), c = image.channels();
  if (w < 2 || h < 2 || w % 2 != 0 || h % 2 != 0 || image.empty()) return std::nullopt;
  const bool cube = image.geometry() == ImageGeometry::kCube;
  SphericalImage out = cube ? SphericalImage::cube(w / 2, c) : SphericalImage::equirect(w / 2, h / 2, c);
  const int faces = cube ? 6 : 1;
  for (int f = 0; f < faces; ++f) {
    for (int j = 0; j < h / 2; ++j) {
      for (int i = 0; i < w / 2; ++i) {
        float* o = out.pixel(out.index(f, i, j));
        const float* a = image.pixel(image.index(f, 2 * i, 2 * j));
        const float* b = image.pixel(image.index(f, 2 * i + 1, 2 * j));
        const float* d = image.pixel(image.index(f, 2 * i, 2 * j + 1));
        const float* e = image.pixel(image.index(f, 2 * i + 1, 2 * j + 1));
        for (int k = 0; k < c; ++k) o[k] = 0.25f * ((a[k] + b[k]) + (d[k] + e[k]));
      }
    }
  }
  return out;
}

}  // namespace sphc
