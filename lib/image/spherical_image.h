// A spherical image in memory: either a cube map (six n x n faces in the survey's cube
// parametrization, see cube_geometry.h) or an equirectangular (latitude-longitude) map.
//
// Equirect convention (z up, as Blender's): pixel column u in [0, 1) from the left, row v in
// [0, 1] from the top; theta = pi * v, phi = 2 pi (1/2 - u). The image centre looks along +x and
// the image is not mirrored when seen from inside the sphere.
//
// Values are linear floats, channel-interleaved; how files map to this is in image/io.h.
#pragma once

#include <cstddef>
#include <vector>

#include "core/sphere.h"
#include "core/tap.h"

namespace sphc {

enum class ImageGeometry { kCube, kEquirect };

class SphericalImage {
 public:
  SphericalImage() = default;
  static SphericalImage cube(int face_size, int channels);
  static SphericalImage equirect(int width, int height, int channels);

  ImageGeometry geometry() const { return geometry_; }
  // Cube: width() == height() == face size; equirect: the image size.
  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  size_t pixel_count() const { return pixel_count_; }
  bool empty() const { return pixel_count_ == 0; }

  float* pixel(size_t index) { return data_.data() + index * channels_; }
  const float* pixel(size_t index) const { return data_.data() + index * channels_; }
  std::vector<float>& data() { return data_; }
  const std::vector<float>& data() const { return data_; }

  // Index of cube texel (face, i, j) or equirect pixel (i, j) (face ignored).
  size_t index(int face, int i, int j) const {
    return (static_cast<size_t>(face) * height_ + j) * width_ + i;
  }
  // The unit direction through the centre of pixel `index`, or of pixel (face, i, j) (the same
  // numbers, without the divisions that split an index).
  Vec3 pixel_direction(size_t index) const;
  Vec3 pixel_direction(int face, int i, int j) const;
  // The exact solid angle the pixel covers.
  double pixel_solid_angle(size_t index) const;
  // Continuous bilinear lookup, seamless across cube edges, the equirect wrap and the poles.
  void lookup(const Vec3& d, float* out) const;
  // The same interpolation as pixel-index taps (at most 4), shared by images of one layout.
  int lookup_taps(const Vec3& d, Tap* taps) const;
  // Applies taps from lookup_taps() to this image's pixels.
  void apply_taps(const Tap* taps, int count, float* out) const;
  // The same image layout filled by f(direction, out) at every pixel centre.
  template <class F>
  void fill(F&& f) {
    for (size_t p = 0; p < pixel_count_; ++p) f(pixel_direction(p), pixel(p));
  }

 private:
  ImageGeometry geometry_ = ImageGeometry::kCube;
  int width_ = 0, height_ = 0, channels_ = 0;
  size_t pixel_count_ = 0;
  std::vector<float> data_;
};

// True when a and b have the same geometry, size and channel count.
bool same_layout(const SphericalImage& a, const SphericalImage& b);

}  // namespace sphc
