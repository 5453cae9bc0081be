// The octahedral map (survey Sec. 3.4, Listing 4): directions projected onto the octahedron
// |x| + |y| + |z| = 1, one n x n chart.
//   sphere: the upper half is the inner diamond |a| + |b| <= 1 of the square (a, b) in [-1, 1]^2,
//           the lower half is folded into the corners (a, b) = ((1 - |y|) sgn x, (1 - |x|) sgn y).
//   hemi:   the upper half rotated by 45 degrees to fill the square: a = (x - y), b = (x + y)
//           (L1-normalized), so the square's border is the horizon.
// Chart x = a/2 + 1/2, y = b/2 + 1/2.
// Reconstruction: bilinear; on the sphere the border texels are continued by their mirror images
// across the fold (the survey's "180 degree rotations of the same map"), found by TexelAtlas; on
// the hemisphere the border (horizon) clamps.
// Storage: n^2 texels, row-major.
#include <algorithm>
#include <cmath>

#include "grid/chart_atlas.h"
#include "grid/grid_families.h"
#include "grid/grid_model.h"
#include "model/registry.h"

namespace sphc {
namespace {

constexpr int kMaxOctaSize = 8192;

double sign_of(double v) { return v >= 0 ? 1.0 : -1.0; }

class OctaMapping final : public ChartMapping {
 public:
  explicit OctaMapping(bool hemi) : hemi_(hemi) {}
  int chart_count() const override { return 1; }
  ChartPoint locate(const Vec3& d) const override {
    const double z = hemi_ ? std::max(0.0, d.z) : d.z;  // hemi: below the horizon -> horizon
    double l1 = std::abs(d.x) + std::abs(d.y) + std::abs(z);
    Vec3 v(d.x, d.y, z);
    if (l1 < 1e-300) {  // hemi only: -z clamps to the horizon point +x
      v = Vec3(1, 0, 0);
      l1 = 1;
    }
    const double x = v.x / l1, y = v.y / l1;
    double a, b;
    if (hemi_) {
      a = x - y;
      b = x + y;
    } else if (z >= 0) {
      a = x;
      b = y;
    } else {  // Listing 4 without the missing absolute values
      a = (1 - std::abs(y)) * sign_of(x);
      b = (1 - std::abs(x)) * sign_of(y);
    }
    return {0, std::clamp(a * 0.5 + 0.5, 0.0, 1.0), std::clamp(b * 0.5 + 0.5, 0.0, 1.0)};
  }
  Vec3 position(int, double cx, double cy) const override {
    const double a = 2 * cx - 1, b = 2 * cy - 1;
    if (hemi_) {
      const double x = (a + b) / 2, y = (b - a) / 2;
      return normalize(Vec3(x, y, 1 - std::abs(x) - std::abs(y)));
    }
    const double z = 1 - std::abs(a) - std::abs(b);
    if (z >= 0) return normalize(Vec3(a, b, z));
    return normalize(Vec3((1 - std::abs(b)) * sign_of(a), (1 - std::abs(a)) * sign_of(b), z));
  }

 private:
  bool hemi_;
};

class OctaModel final : public GridModel {
 public:
  OctaModel(ModelContext context, GridFit fit, int size)
      : GridModel(context, fit),
        size_(size),
        mapping_(context.domain == Domain::kHemisphere),
        atlas_(mapping_, size, size,
               context.domain == Domain::kHemisphere ? ChartBorder::kClamp : ChartBorder::kSeamless) {}

  ModelKind kind() const override { return ModelKind::kOcta; }
  std::string spec() const override { return "octa:size=" + std::to_string(size_) + ",fit=" + fit_name(); }
  size_t support_count() const override { return atlas_.texel_count(); }
  int taps(const Vec3& d, Tap* out) const override { return atlas_.taps(d, out); }
  bool local_point(const Vec3& d, LocalPoint* p) const override {
    *p = atlas_.local_point(mapping_.locate(d));
    return true;
  }
  const ChartGrid* chart_grid() const override { return &grid_; }
  int local_taps(const LocalPoint& p, Tap* out) const override { return atlas_.local_taps(p, out); }
  uint32_t cell(const Vec3& d) const override { return atlas_cell(atlas_, mapping_.locate(d), d); }
  Vec3 support_direction(size_t index) const override { return atlas_.texel_direction(index); }
  void write_config(format::ByteWriter& w) const override { w.varint(static_cast<uint64_t>(size_)); }
  nlohmann::json describe() const override {
    auto j = GridModel::describe();
    j["size"] = size_;
    const AreaDeviation a = limit_area_deviation(mapping_, domain_solid_angle(context().domain), 128);
    j["area_deviation"] = {a.min, a.max};
    j["area_deviation_resolution"] = "cells of a 128^2 grid (4^2-point quadrature each)";
    return j;
  }

 private:
  int size_;
  OctaMapping mapping_;
  TexelAtlas atlas_;
  AtlasChartGrid grid_{atlas_};
};

}  // namespace

ModelFamily octa_family() {
  ModelFamily f;
  f.name = "octa";
  f.kind = ModelKind::kOcta;
  f.summary = "octahedral map, n x n texels (45-degree rotated variant on the hemisphere), seamless fold";
  f.section = "3.4";
  f.params = {{"size", "n: texels per side (default: the largest that fits the budget)", "", {}}, grid_fit_param()};
  f.domains = {Domain::kSphere, Domain::kHemisphere};
  set_sized_grid_factory(f, kMaxOctaSize, "size", [](const ModelContext& context, GridFit fit, int n) {
    return std::unique_ptr<Model>(std::make_unique<OctaModel>(context, fit, n));
  });
  return f;
}

}  // namespace sphc
