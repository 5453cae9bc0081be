// The Isocube (survey Sec. 3.7, Listing 7; Wan et al. 2007): an equal-area remapping of the
// sphere onto the unit cube, stored as an ordinary cube map (image/cube_geometry.h layout).
//   t = 2 phi / pi in [-1/2, 7/2), k = floor(t + 1/2) (the side face around phi = k pi/2)
//   equatorial zone |z| <= 2/3: (a, b) = (1, t); polar caps: a = sqrt(3 (1 - |z|)), b = t a
//   (X, Y) = A_k (a, b), Z = clamp(3/2 z, -1, 1), with the survey's matrices A_k (verified).
// Why equal area: in the zone, the side face coordinates are linear in phi and z (Archimedes);
// in a cap, the square ring max(|X|,|Y|) = a has area 4a^2 proportional to the cap area
// 2pi a^2 / 3 within it, and the position along the ring is linear in phi.
// Reconstruction: bilinear on the cube texels in isocube coordinates, seamless across the cube
// edges (TexelAtlas), so the cube map's corner handling is not needed here.
#include <algorithm>
#include <cmath>

#include "grid/chart_atlas.h"
#include "grid/grid_families.h"
#include "grid/grid_model.h"
#include "image/cube_geometry.h"
#include "model/registry.h"

namespace sphc {

// Survey Sec. 3.7: A_k as rows {{a11, a12}, {a21, a22}}.
constexpr double kIsocubeA[4][2][2] = {{{1, 0}, {0, 2}}, {{2, -2}, {1, 0}}, {{-1, 0}, {4, -2}}, {{-6, 2}, {-1, 0}}};

Vec3 isocube_to_cube(const Vec3& d) {
  double t = 2 / kPi * std::atan2(d.y, d.x);
  if (t < -0.5) t += 4;
  const double az = std::abs(d.z);
  double a = 1, b = t;
  if (az > 2.0 / 3.0) {
    a = std::sqrt(3 * (d.x * d.x + d.y * d.y) / (1 + az));  // sqrt(3 (1 - |z|)), exact at the poles
    b = t * a;
  }
  const int k = std::clamp(static_cast<int>(std::floor(t + 0.5)), 0, 3);
  const auto& A = kIsocubeA[k];
  return {A[0][0] * a + A[0][1] * b, A[1][0] * a + A[1][1] * b, std::clamp(1.5 * d.z, -1.0, 1.0)};
}

Vec3 isocube_from_cube(const Vec3& c) {
  const double m = std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)});
  const double X = c.x / m, Y = c.y / m, Z = c.z / m;
  double a, t, z;
  if (std::abs(Z) >= std::max(std::abs(X), std::abs(Y))) {  // a cap face
    a = std::max(std::abs(X), std::abs(Y));
    z = (1 - a * a / 3) * (Z >= 0 ? 1 : -1);
  } else {
    a = 1;
    z = Z / 1.5;
  }
  if (a <= 0) return {0, 0, z >= 0 ? 1.0 : -1.0};
  // Invert (X, Y) = A_k (a, t a) on the side of the square ring the point lies on.
  if (X >= std::abs(Y)) t = Y / (2 * a);
  else if (Y >= std::abs(X)) t = 1 - X / (2 * a);
  else if (-X >= std::abs(Y)) t = 2 - Y / (2 * a);
  else t = 3 + X / (2 * a);
  const double phi = t * kPi / 2;
  const double s = std::sqrt(std::max(0.0, (1 - z) * (1 + z)));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

namespace {

constexpr int kMaxIsocubeSize = 4096;

class IsocubeMapping final : public ChartMapping {
 public:
  int chart_count() const override { return 6; }
  ChartPoint locate(const Vec3& d) const override {
    const CubeCoord c = cube_coord(isocube_to_cube(d));
    return {c.face, c.u, c.v};
  }
  Vec3 position(int face, double x, double y) const override { return isocube_from_cube(cube_direction(face, x, y)); }
};

class IsocubeModel final : public GridModel {
 public:
  IsocubeModel(ModelContext context, GridFit fit, int size)
      : GridModel(context, fit), size_(size), atlas_(mapping_, size, size, ChartBorder::kSeamless) {}

  ModelKind kind() const override { return ModelKind::kIsocube; }
  std::string spec() const override { return "isocube:size=" + std::to_string(size_) + ",fit=" + fit_name(); }
  size_t support_count() const override { return atlas_.texel_count(); }
  int taps(const Vec3& d, Tap* out) const override { return atlas_.taps(d, out); }
  bool local_point(const Vec3& d, LocalPoint* p) const override {
    *p = atlas_.local_point(mapping_.locate(d));
    return true;
  }
  int local_taps(const LocalPoint& p, Tap* out) const override { return atlas_.local_taps(p, out); }
  const ChartGrid* chart_grid() const override { return &grid_; }
  uint32_t cell(const Vec3& d) const override { return atlas_cell(atlas_, mapping_.locate(d), d); }
  Vec3 support_direction(size_t index) const override { return atlas_.texel_direction(index); }
  void write_config(format::ByteWriter& w) const override { w.varint(static_cast<uint64_t>(size_)); }
  nlohmann::json describe() const override {
    auto j = GridModel::describe();
    j["face_size"] = size_;
    const AreaDeviation a = limit_area_deviation(mapping_, kFourPi, 128);
    j["area_deviation"] = {a.min, a.max};
    j["area_deviation_resolution"] = "cells of a 128^2 grid (4^2-point quadrature each) per face";
    return j;
  }

 private:
  int size_;
  IsocubeMapping mapping_;
  TexelAtlas atlas_;
  AtlasChartGrid grid_{atlas_};
};

}  // namespace

ModelFamily isocube_family() {
  ModelFamily f;
  f.name = "isocube";
  f.kind = ModelKind::kIsocube;
  f.summary = "Isocube: equal-area remapping stored as a 6 n x n cube map, seamless bilinear";
  f.section = "3.7";
  f.params = {{"size", "face size n in texels (default: the largest that fits the budget)", "", {}},
              grid_fit_param()};
  f.domains = {Domain::kSphere};
  set_sized_grid_factory(f, kMaxIsocubeSize, "face size", [](const ModelContext& context, GridFit fit, int n) {
    return std::unique_ptr<Model>(std::make_unique<IsocubeModel>(context, fit, n));
  });
  return f;
}

}  // namespace sphc
