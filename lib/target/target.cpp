#include "target/target.h"

#include <cmath>

#include "core/parallel.h"
#include "image/cube_geometry.h"

namespace sphc {
namespace {

// Per-pixel geometry from small tables instead of per-pixel trigonometry: an equirect row
// shares theta and its solid angle, a column shares phi; the six cube faces share one table
// of texel solid angles.
struct GeometryTables {
  std::vector<double> sin_theta, cos_theta, row_solid_angle;  // equirect, per row
  std::vector<double> cos_phi, sin_phi;                       // equirect, per column
  std::vector<double> face_solid_angle;                       // cube, per texel of one face
};

GeometryTables make_tables(const SphericalImage& image) {
  GeometryTables t;
  const int w = image.width(), h = image.height();
  if (image.geometry() == ImageGeometry::kCube) {
    t.face_solid_angle.resize(static_cast<size_t>(w) * h);
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) t.face_solid_angle[static_cast<size_t>(j) * w + i] = cube_texel_solid_angle(w, i, j);
    }
    return t;
  }
  for (int j = 0; j < h; ++j) {
    const double theta = kPi * (j + 0.5) / h;
    t.sin_theta.push_back(std::sin(theta));
    t.cos_theta.push_back(std::cos(theta));
    t.row_solid_angle.push_back((std::cos(kPi * j / h) - std::cos(kPi * (j + 1) / h)) * kTwoPi / w);
  }
  for (int i = 0; i < w; ++i) {
    const double phi = kTwoPi * (0.5 - (i + 0.5) / w);
    t.cos_phi.push_back(std::cos(phi));
    t.sin_phi.push_back(std::sin(phi));
  }
  return t;
}

}  // namespace

Target::Target(const SphericalImage& image, Domain domain, int threads) : image_(&image), domain_(domain) {
  const size_t n = image.pixel_count();
  const GeometryTables tables = make_tables(image);
  const size_t w = static_cast<size_t>(image.width()), per_face = w * static_cast<size_t>(image.height());
  directions_.resize(n);
  solid_angles_.resize(n);
  // Every pixel's geometry is independent of the others: any split gives the same result.
  parallel_chunks(n, 1 << 16, threads, [&](size_t begin, size_t end, size_t) {
    for (size_t p = begin; p < end; ++p) {
      if (image.geometry() == ImageGeometry::kCube) {
        directions_[p] = image.pixel_direction(p);
        solid_angles_[p] = tables.face_solid_angle[p % per_face];
      } else {
        const size_t j = p / w, i = p % w;
        directions_[p] = Vec3(tables.sin_theta[j] * tables.cos_phi[i], tables.sin_theta[j] * tables.sin_phi[i],
                              tables.cos_theta[j]);
        solid_angles_[p] = tables.row_solid_angle[j];
      }
    }
  });
  if (domain == Domain::kSphere) {
    pixel_index_.resize(n);
    for (size_t p = 0; p < n; ++p) pixel_index_[p] = p;
  } else {
    size_t kept = 0;
    for (size_t p = 0; p < n; ++p) {
      if (!in_domain(domain, directions_[p])) continue;
      directions_[kept] = directions_[p];
      solid_angles_[kept] = solid_angles_[p];
      pixel_index_.push_back(p);
      ++kept;
    }
    directions_.resize(kept);
    solid_angles_.resize(kept);
    directions_.shrink_to_fit();
    solid_angles_.shrink_to_fit();
  }
  for (double a : solid_angles_) total_solid_angle_ += a;
}

}  // namespace sphc
