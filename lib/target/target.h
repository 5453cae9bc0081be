// The target function of a fit (survey Sec. 2.2): the set S of the input's pixel centres inside
// the domain, with their directions, solid angles and values. Fits see S, metrics are computed
// on S, and the source image serves continuous (bilinear) lookups between the samples.
#pragma once

#include <cstddef>
#include <vector>

#include "core/sphere.h"
#include "image/spherical_image.h"

namespace sphc {

class Target {
 public:
  // Keeps a reference to `image`, which must outlive the target. `threads` only speeds up the
  // construction; the result does not depend on it.
  Target(const SphericalImage& image, Domain domain, int threads = 1);

  const SphericalImage& image() const { return *image_; }
  Domain domain() const { return domain_; }
  int channels() const { return image_->channels(); }
  size_t size() const { return directions_.size(); }

  const Vec3& direction(size_t s) const { return directions_[s]; }
  double solid_angle(size_t s) const { return solid_angles_[s]; }
  const float* value(size_t s) const { return image_->pixel(pixel_index_[s]); }
  size_t pixel_index(size_t s) const { return pixel_index_[s]; }
  const std::vector<Vec3>& directions() const { return directions_; }
  const std::vector<double>& solid_angles() const { return solid_angles_; }
  // Sum of the samples' solid angles: 4 pi on the sphere, about 2 pi on the hemisphere.
  double total_solid_angle() const { return total_solid_angle_; }
  // Continuous lookup of the input at any direction.
  void lookup(const Vec3& d, float* out) const { image_->lookup(d, out); }

 private:
  const SphericalImage* image_;
  Domain domain_;
  std::vector<Vec3> directions_;
  std::vector<double> solid_angles_;
  std::vector<size_t> pixel_index_;
  double total_solid_angle_ = 0;
};

}  // namespace sphc
