#include "target/target.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "image/cube_geometry.h"

namespace sphc {

Target::Target(const SphericalImage& image, Domain domain, int threads)
    : image_(&image), domain_(domain), threads_(threads) {
  const int w = image.width(), h = image.height();
  const bool cube = image.geometry() == ImageGeometry::kCube;
  if (cube) {
    tables_.face_solid_angle.resize(static_cast<size_t>(w) * h);
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) tables_.face_solid_angle[static_cast<size_t>(j) * w + i] = cube_texel_solid_angle(w, i, j);
    }
  } else {
    for (int j = 0; j < h; ++j) {
      const double theta = kPi * (j + 0.5) / h;
      tables_.sin_theta.push_back(std::sin(theta));
      tables_.cos_theta.push_back(std::cos(theta));
      tables_.row_solid_angle.push_back((std::cos(kPi * j / h) - std::cos(kPi * (j + 1) / h)) * kTwoPi / w);
    }
    for (int i = 0; i < w; ++i) {
      const double phi = kTwoPi * (0.5 - (i + 0.5) / w);
      tables_.cos_phi.push_back(std::cos(phi));
      tables_.sin_phi.push_back(std::sin(phi));
    }
  }
  const size_t n = image.pixel_count(), width = static_cast<size_t>(w);
  // Kept pixels per equirect row: the rows view exists when each row is kept or dropped whole.
  std::vector<size_t> kept_in_row(cube ? 0 : static_cast<size_t>(h), width);
  if (domain == Domain::kSphere) {
    // Every pixel is a sample: the per-sample geometry waits for its first use. The total is
    // summed in pixel order, as over the per-sample array.
    size_ = n;
    if (cube) {
      for (size_t face = 0; face < n / tables_.face_solid_angle.size(); ++face) {
        for (double a : tables_.face_solid_angle) total_solid_angle_ += a;
      }
    } else {
      for (double a : tables_.row_solid_angle) {
        for (size_t i = 0; i < width; ++i) total_solid_angle_ += a;
      }
    }
  } else {
    Samples all = all_pixels();
    std::fill(kept_in_row.begin(), kept_in_row.end(), 0);
    size_t kept = 0;
    for (size_t p = 0; p < n; ++p) {
      if (!in_domain(domain, all.directions[p])) continue;
      all.directions[kept] = all.directions[p];
      all.solid_angles[kept] = all.solid_angles[p];
      pixel_index_.push_back(p);
      if (!cube) ++kept_in_row[p / width];
      ++kept;
    }
    all.directions.resize(kept);
    all.solid_angles.resize(kept);
    all.directions.shrink_to_fit();
    all.solid_angles.shrink_to_fit();
    for (double a : all.solid_angles) total_solid_angle_ += a;
    size_ = kept;
    samples_ = std::move(all);
    samples_ready_.store(true, std::memory_order_release);
  }
  if (!cube && std::all_of(kept_in_row.begin(), kept_in_row.end(), [&](size_t k) { return k == 0 || k == width; })) {
    for (size_t j = 0; j < kept_in_row.size(); ++j) {
      if (kept_in_row[j] == 0) continue;
      equirect_rows_.rows.push_back(static_cast<int>(j));
      equirect_rows_.cos_theta.push_back(tables_.cos_theta[j]);
      equirect_rows_.sin_theta.push_back(tables_.sin_theta[j]);
      equirect_rows_.solid_angle.push_back(tables_.row_solid_angle[j]);
    }
    equirect_rows_.cos_phi = tables_.cos_phi;
    equirect_rows_.sin_phi = tables_.sin_phi;
  }
}

Vec3 Target::pixel_direction(size_t p) const {
  const SphericalImage& image = *image_;
  if (image.geometry() == ImageGeometry::kCube) return image.pixel_direction(p);
  const size_t w = static_cast<size_t>(image.width());
  return pixel_direction(0, static_cast<int>(p % w), static_cast<int>(p / w));
}

Vec3 Target::pixel_direction(int face, int i, int j) const {
  if (image_->geometry() == ImageGeometry::kCube) return image_->pixel_direction(face, i, j);
  return Vec3(tables_.sin_theta[j] * tables_.cos_phi[i], tables_.sin_theta[j] * tables_.sin_phi[i],
              tables_.cos_theta[j]);
}

Target::Samples Target::all_pixels() const {
  const SphericalImage& image = *image_;
  const size_t n = image.pixel_count();
  const bool cube = image.geometry() == ImageGeometry::kCube;
  const size_t w = static_cast<size_t>(image.width()), per_face = w * static_cast<size_t>(image.height());
  Samples s;
  s.directions.resize(n);
  s.solid_angles.resize(n);
  // Every pixel's geometry is independent of the others: any split gives the same result.
  parallel_chunks(n, 1 << 16, threads_, [&](size_t begin, size_t end, size_t) {
    for (size_t p = begin; p < end; ++p) {
      s.directions[p] = pixel_direction(p);
      s.solid_angles[p] = cube ? tables_.face_solid_angle[p % per_face] : tables_.row_solid_angle[p / w];
    }
  });
  return s;
}

// Only the sphere gets here (other domains build their samples in the constructor).
void Target::build_samples() const {
  std::call_once(samples_once_, [this] {
    samples_ = all_pixels();
    samples_ready_.store(true, std::memory_order_release);
  });
}

}  // namespace sphc
