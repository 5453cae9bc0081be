// The polar coordinate map (survey Sec. 3.1) and its equal-area variant (Eq. 1).
//
// Layout: size=n gives 2n columns in phi and n rows in theta on the sphere, n/2 rows on the
// hemisphere (n even there), plus one value per pole. Row coordinate: v = theta / pi (polar) or
// v = (1 - cos theta) / 2 (polar-ea, Eq. 1 rewritten: sin(theta - pi/2) = -cos theta); on the
// hemisphere v spans [0, pi/2] resp. z in [1, 0]. Column u = phi / 2pi with phi = atan2(y, x)
// in the z-up frame of Sec. 2.3 (Listing 1 uses y up: see docs/errata.md).
//
// Reconstruction: bilinear between texel centres, wrapping in phi. Between the pole and the
// centres of the first row, the row's phi-interpolated value is blended linearly with the
// pole's own value, so the map is continuous at the poles (any finite texel set around a pole
// would otherwise give a value that depends on the direction of approach).
// Storage: 2n x rows texel values (row-major from the north), then north pole, then south pole
// (sphere only).
#include <algorithm>
#include <cmath>

#include "grid/chart_atlas.h"
#include "grid/grid_families.h"
#include "grid/grid_model.h"
#include "model/registry.h"

namespace sphc {
namespace {

constexpr int kMaxPolarSize = 4096;

class PolarModel final : public GridModel, private ChartMapping {
 public:
  PolarModel(ModelContext context, GridFit fit, int size, bool equal_area)
      : GridModel(context, fit),
        size_(size),
        equal_area_(equal_area),
        hemi_(context.domain == Domain::kHemisphere),
        columns_(2 * size),
        rows_(hemi_ ? size / 2 : size) {}

  ModelKind kind() const override { return equal_area_ ? ModelKind::kPolarEqualArea : ModelKind::kPolar; }
  std::string spec() const override {
    return std::string(equal_area_ ? "polar-ea" : "polar") + ":size=" + std::to_string(size_) + ",fit=" + fit_name();
  }
  size_t support_count() const override { return texels() + (hemi_ ? 1 : 2); }

  int taps(const Vec3& d, Tap* out) const override {
    LocalPoint p;
    local_point(d, &p);
    return local_taps(p, out);
  }
  // Patches (0, ia, j): ia is the column of the lower tap (wrapped), j the lower row, or -1 for
  // the band between the north pole and the first row, rows for the band between the last row
  // and the south pole (the horizon band on the hemisphere). In the pole bands fy is the row's
  // share, linear in the row coordinate.
  bool local_point(const Vec3& d, LocalPoint* out) const override {
    const ChartPoint p = locate(d);
    const double x = p.x * columns_ - 0.5, y = p.y * rows_ - 0.5;
    const int i0 = static_cast<int>(std::floor(x));
    const int ia = (i0 + columns_) % columns_;
    const double fx = x - i0;
    if (y < 0) {
      *out = {{0, ia, -1}, fx, (y + 0.5) / 0.5};
    } else if (y > rows_ - 1 || rows_ == 1) {
      *out = {{0, ia, rows_}, fx, (rows_ - 0.5 - y) / 0.5};
    } else {
      const int j0 = std::min(static_cast<int>(std::floor(y)), rows_ - 2);
      *out = {{0, ia, j0}, fx, y - j0};
    }
    return true;
  }
  int local_taps(const LocalPoint& p, Tap* out) const override {
    const int ia = p.patch.i, ib = (ia + 1) % columns_, j = p.patch.j;
    const double fx = p.fx, fy = p.fy;
    auto row = [&](int r, double w, Tap* t) {
      t[0] = Tap{static_cast<uint32_t>(r * columns_ + ia), w * (1 - fx)};
      t[1] = Tap{static_cast<uint32_t>(r * columns_ + ib), w * fx};
    };
    if (j < 0) {
      row(0, fy, out);
      out[2] = Tap{static_cast<uint32_t>(texels()), 1 - fy};
      return 3;
    }
    if (j >= rows_) {
      if (hemi_) {  // the horizon row: clamp
        row(rows_ - 1, 1.0, out);
        return 2;
      }
      row(rows_ - 1, fy, out);
      out[2] = Tap{static_cast<uint32_t>(texels() + 1), 1 - fy};
      return 3;
    }
    row(j, 1 - fy, out);
    row(j + 1, fy, out + 2);
    return 4;
  }

  // The largest of the four texel taps; the pole bands take the default (pole or row texel).
  uint32_t cell(const Vec3& d) const override {
    const ChartPoint p = locate(d);
    const double x = p.x * columns_ - 0.5, y = p.y * rows_ - 0.5;
    if (y < 0 || y > rows_ - 1 || rows_ == 1) return GridModel::cell(d);
    const int i0 = static_cast<int>(std::floor(x));
    const int j0 = std::min(static_cast<int>(std::floor(y)), rows_ - 2);
    const int i = ((x - i0 > 0.5 ? i0 + 1 : i0) + columns_) % columns_;
    return static_cast<uint32_t>((y - j0 > 0.5 ? j0 + 1 : j0) * columns_ + i);
  }

  // The pole cells: the first row's cells reach into them at every column centre.
  bool convex_cell(uint32_t cell) const override { return cell < texels(); }
  Vec3 support_direction(size_t index) const override {
    if (index == texels()) return Vec3(0, 0, 1);
    if (index == texels() + 1) return Vec3(0, 0, -1);
    return position(0, (index % columns_ + 0.5) / columns_, (index / columns_ + 0.5) / rows_);
  }
  void write_config(format::ByteWriter& w) const override { w.varint(static_cast<uint64_t>(size_)); }
  nlohmann::json describe() const override {
    auto j = GridModel::describe();
    j["columns"] = columns_;
    j["rows"] = rows_;
    j["poles"] = hemi_ ? 1 : 2;
    const AreaDeviation a = limit_area_deviation(*this, domain_solid_angle(context().domain), 128);
    j["area_deviation"] = {a.min, a.max};
    j["area_deviation_resolution"] = "cells of a 128^2 grid (4^2-point quadrature each)";
    return j;
  }

  // ChartMapping: one chart, x = phi / 2pi, y = the row coordinate v.
  int chart_count() const override { return 1; }
  // The equal-area rows need only z, not theta (a hypot and an atan2).
  ChartPoint locate(const Vec3& d) const override {
    double v, phi;
    if (equal_area_) {
      v = hemi_ ? 1 - d.z : (1 - d.z) / 2;
      phi = azimuth(d);
    } else {
      const Spherical s = to_spherical(d);
      v = hemi_ ? s.theta / (kPi / 2) : s.theta / kPi;
      phi = s.phi;
    }
    return {0, phi / kTwoPi, std::clamp(v, 0.0, 1.0)};
  }
  Vec3 position(int, double x, double y) const override {
    const double phi = x * kTwoPi;
    if (equal_area_) {
      const double z = hemi_ ? 1 - y : 1 - 2 * y;
      const double r = std::sqrt(std::max(0.0, 1 - z * z));
      return {r * std::cos(phi), r * std::sin(phi), z};
    }
    return from_spherical(y * (hemi_ ? kPi / 2 : kPi), phi);
  }

 private:
  size_t texels() const { return static_cast<size_t>(columns_) * rows_; }
  int size_;
  bool equal_area_, hemi_;
  int columns_, rows_;
};

ModelFamily polar_family_for(bool equal_area) {
  ModelFamily f;
  f.name = equal_area ? "polar-ea" : "polar";
  f.kind = equal_area ? ModelKind::kPolarEqualArea : ModelKind::kPolar;
  f.summary = equal_area ? "polar map with equal-area rows (v = (1 - cos theta) / 2), 2n x n texels + poles"
                         : "polar coordinate map, 2n x n texels (2n x n/2 on the hemisphere) + pole values";
  f.section = equal_area ? "3.1, Eq. 1" : "3.1";
  f.params = {{"size", "n: 2n columns, n rows (n/2 on the hemisphere, n even) (default: the largest that fits)",
               "", {}},
              grid_fit_param()};
  f.domains = {Domain::kSphere, Domain::kHemisphere};
  const std::string name = f.name;
  f.create = [equal_area, name](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const bool hemi = context.domain == Domain::kHemisphere;
    const auto size = params.get_int("size", hemi ? 2 : 1, kMaxPolarSize);
    const GridFit fit = read_grid_fit(params);
    if (size) {
      if (hemi && *size % 2) return Status::Invalid(name + ": size must be even on the hemisphere (n/2 rows)");
      return std::unique_ptr<Model>(std::make_unique<PolarModel>(context, fit, static_cast<int>(*size), equal_area));
    }
    if (params.has("size")) return Status::Invalid(name + ": bad size");
    if (context.budget == 0) return Status::Invalid(name + ": give a byte budget (-b) or size=N");
    const int step = hemi ? 2 : 1;
    return largest_within_budget(name, 1, kMaxPolarSize / step, context.budget, [&](int k) {
      return std::make_unique<PolarModel>(context, fit, k * step, equal_area);
    });
  };
  f.decode = [equal_area, name](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const uint64_t size = config.varint();
    if (!config.ok()) return config.status();
    const bool hemi = context.domain == Domain::kHemisphere;
    if (size < (hemi ? 2u : 1u) || size > kMaxPolarSize || (hemi && size % 2)) {
      return Status::Corrupt(name + ": size " + std::to_string(size) + " invalid (range [1, " +
                             std::to_string(kMaxPolarSize) + "], even on the hemisphere)");
    }
    return std::unique_ptr<Model>(
        std::make_unique<PolarModel>(context, GridFit::kArea, static_cast<int>(size), equal_area));
  };
  return f;
}

}  // namespace

ModelFamily polar_family() { return polar_family_for(false); }
ModelFamily polar_equal_area_family() { return polar_family_for(true); }

}  // namespace sphc
