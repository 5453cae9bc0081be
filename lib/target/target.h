// The target function of a fit (survey Sec. 2.2): the set S of the input's pixel centres inside
// the domain, with their directions, solid angles and values. Fits see S, metrics are computed
// on S, and the source image serves continuous (bilinear) lookups between the samples.
#pragma once

#include <atomic>
#include <cstddef>
#include <mutex>
#include <vector>

#include "core/sphere.h"
#include "image/spherical_image.h"

namespace sphc {

class Target {
 public:
  // Keeps a reference to `image`, which must outlive the target. `threads` only speeds up the
  // construction; the result does not depend on it.
  Target(const SphericalImage& image, Domain domain, int threads = 1);
  Target(const Target&) = delete;
  Target& operator=(const Target&) = delete;

  const SphericalImage& image() const { return *image_; }
  Domain domain() const { return domain_; }
  int channels() const { return image_->channels(); }
  size_t size() const { return size_; }

  // Per-sample geometry. On the sphere it is built on the first call (by any thread; the
  // others wait), so fits that work from equirect_rows() never pay for it: 32 bytes a texel,
  // 270 MB at 4096 x 2048.
  const Vec3& direction(size_t s) const { return samples().directions[s]; }
  double solid_angle(size_t s) const { return samples().solid_angles[s]; }
  const std::vector<Vec3>& directions() const { return samples().directions; }
  const std::vector<double>& solid_angles() const { return samples().solid_angles; }
  // The direction of image pixel p, computed (the same numbers as direction(s) on the sphere,
  // where s = p): for walks that need the directions of a few pixels spread over the input, to
  // which reading the per-sample array costs a cache miss each.
  Vec3 pixel_direction(size_t p) const;
  // The same for pixel (face, i, j) of the image (face 0 of an equirect), without the divisions
  // that split an index.
  Vec3 pixel_direction(int face, int i, int j) const;
  const float* value(size_t s) const { return image_->pixel(pixel_index(s)); }
  // On the sphere every pixel is a sample, in pixel order, and no index table is stored.
  size_t pixel_index(size_t s) const { return pixel_index_.empty() ? s : pixel_index_[s]; }
  // Sum of the samples' solid angles: 4 pi on the sphere, about 2 pi on the hemisphere.
  double total_solid_angle() const { return total_solid_angle_; }

  // Equirect targets only (else nullptr). A row of an equirect image has one theta, hence one
  // solid angle, and a domain keeps or drops it whole, so the samples are whole rows in row
  // order: sample s = r * width + i is column i of image row `rows[r]`, its direction is
  // (sin_theta[r] cos_phi[i], sin_theta[r] sin_phi[i], cos_theta[r]) (the same numbers as
  // direction(s)) and its solid angle solid_angle[r]; a row's values are contiguous,
  // value(r * width + i) = value(r * width) + i * channels(). Lets separable fits work row by row.
  struct EquirectRows {
    std::vector<int> rows;
    std::vector<double> cos_theta, sin_theta, solid_angle;  // per kept row
    std::vector<double> cos_phi, sin_phi;                   // per column
    size_t width() const { return cos_phi.size(); }
  };
  const EquirectRows* equirect_rows() const { return equirect_rows_.rows.empty() ? nullptr : &equirect_rows_; }

  // Continuous lookup of the input at any direction.
  void lookup(const Vec3& d, float* out) const { image_->lookup(d, out); }

 private:
  struct Samples {
    std::vector<Vec3> directions;
    std::vector<double> solid_angles;
  };
  // Per-pixel geometry from small tables instead of per-pixel trigonometry: an equirect row
  // shares theta and its solid angle, a column shares phi; the six cube faces share one table
  // of texel solid angles.
  struct GeometryTables {
    std::vector<double> sin_theta, cos_theta, row_solid_angle;  // equirect, per row
    std::vector<double> cos_phi, sin_phi;                       // equirect, per column
    std::vector<double> face_solid_angle;                       // cube, per texel of one face
  };
  const Samples& samples() const {
    if (!samples_ready_.load(std::memory_order_acquire)) build_samples();
    return samples_;
  }
  void build_samples() const;
  // Directions and solid angles of every pixel, in pixel order.
  Samples all_pixels() const;

  const SphericalImage* image_;
  Domain domain_;
  int threads_;
  GeometryTables tables_;
  size_t size_ = 0;
  std::vector<size_t> pixel_index_;  // empty on the sphere (the identity)
  EquirectRows equirect_rows_;
  double total_solid_angle_ = 0;
  mutable Samples samples_;
  mutable std::once_flag samples_once_;
  mutable std::atomic<bool> samples_ready_{false};
};

}  // namespace sphc
