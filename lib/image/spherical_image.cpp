#include "image/spherical_image.h"

#include <algorithm>
#include <cmath>

#include "image/cube_geometry.h"

namespace sphc {

SphericalImage SphericalImage::cube(int face_size, int channels) {
  SphericalImage img;
  img.geometry_ = ImageGeometry::kCube;
  img.width_ = img.height_ = face_size;
  img.channels_ = channels;
  img.pixel_count_ = 6ull * face_size * face_size;
  img.data_.assign(img.pixel_count_ * channels, 0.0f);
  return img;
}

SphericalImage SphericalImage::equirect(int width, int height, int channels) {
  SphericalImage img;
  img.geometry_ = ImageGeometry::kEquirect;
  img.width_ = width;
  img.height_ = height;
  img.channels_ = channels;
  img.pixel_count_ = static_cast<size_t>(width) * height;
  img.data_.assign(img.pixel_count_ * channels, 0.0f);
  return img;
}

Vec3 SphericalImage::pixel_direction(size_t index) const {
  const size_t per_face = static_cast<size_t>(width_) * height_;
  const int face = static_cast<int>(index / per_face);
  const size_t rem = index % per_face;
  const int j = static_cast<int>(rem / width_), i = static_cast<int>(rem % width_);
  if (geometry_ == ImageGeometry::kCube) {
    return cube_direction(face, (i + 0.5) / width_, (j + 0.5) / height_);
  }
  const double theta = kPi * (j + 0.5) / height_;
  const double phi = kTwoPi * (0.5 - (i + 0.5) / width_);
  return from_spherical(theta, phi);
}

double SphericalImage::pixel_solid_angle(size_t index) const {
  const size_t per_face = static_cast<size_t>(width_) * height_;
  const size_t rem = index % per_face;
  const int j = static_cast<int>(rem / width_), i = static_cast<int>(rem % width_);
  if (geometry_ == ImageGeometry::kCube) return cube_texel_solid_angle(width_, i, j);
  const double z0 = std::cos(kPi * j / height_), z1 = std::cos(kPi * (j + 1) / height_);
  return (z0 - z1) * kTwoPi / width_;
}

void SphericalImage::lookup(const Vec3& d, float* out) const {
  if (geometry_ == ImageGeometry::kCube) {
    cube_bilinear(data_.data(), width_, channels_, d, out);
    return;
  }
  const Spherical s = to_spherical(d);
  double u = 0.5 - s.phi / kTwoPi;
  u -= std::floor(u);
  const double x = u * width_ - 0.5, y = s.theta / kPi * height_ - 0.5;
  const int i0 = static_cast<int>(std::floor(x)), j0 = static_cast<int>(std::floor(y));
  const double fx = x - i0, fy = y - j0;
  // Past a pole the neighbouring row is the same row half a turn away.
  auto at = [&](int i, int j) -> const float* {
    if (j < 0) { j = 0; i += width_ / 2; }
    if (j >= height_) { j = height_ - 1; i += width_ / 2; }
    i %= width_;
    if (i < 0) i += width_;
    return pixel(static_cast<size_t>(j) * width_ + i);
  };
  const float *a = at(i0, j0), *b = at(i0 + 1, j0), *c = at(i0, j0 + 1), *e = at(i0 + 1, j0 + 1);
  for (int ch = 0; ch < channels_; ++ch) {
    out[ch] = static_cast<float>((1 - fy) * ((1 - fx) * a[ch] + fx * b[ch]) + fy * ((1 - fx) * c[ch] + fx * e[ch]));
  }
}

bool same_layout(const SphericalImage& a, const SphericalImage& b) {
  return a.geometry() == b.geometry() && a.width() == b.width() && a.height() == b.height() &&
         a.channels() == b.channels();
}

}  // namespace sphc
