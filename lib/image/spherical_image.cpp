#include "image/spherical_image.h"

#include <algorithm>
#include <cmath>

#include "image/cube_geometry.h"
#include "image/equirect_geometry.h"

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
  return pixel_direction(face, static_cast<int>(rem % width_), static_cast<int>(rem / width_));
}

Vec3 SphericalImage::pixel_direction(int face, int i, int j) const {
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

int SphericalImage::lookup_taps(const Vec3& d, Tap* taps) const {
  if (geometry_ == ImageGeometry::kCube) return cube_bilinear_taps(width_, d, taps);
  return equirect_bilinear_taps(width_, height_, equirect_pixel_point(width_, height_, to_spherical(d)), taps);
}

void SphericalImage::apply_taps(const Tap* taps, int count, float* out) const {
  for (int ch = 0; ch < channels_; ++ch) {
    double v = 0;
    for (int k = 0; k < count; ++k) v += taps[k].weight * data_[static_cast<size_t>(taps[k].index) * channels_ + ch];
    out[ch] = static_cast<float>(v);
  }
}

void SphericalImage::lookup(const Vec3& d, float* out) const {
  Tap taps[4];
  apply_taps(taps, lookup_taps(d, taps), out);
}

bool same_layout(const SphericalImage& a, const SphericalImage& b) {
  return a.geometry() == b.geometry() && a.width() == b.width() && a.height() == b.height() &&
         a.channels() == b.channels();
}

}  // namespace sphc
