// Hemispherical projections (survey Sec. 3.3, Listing 3): a projection of the hemisphere onto
// the unit disc followed by a disc-to-square map, on one n x n texel chart; the sphere uses a
// second chart for z < 0 (mirrored in z).
//   proj=plain    disc point (x, y): orthographic, r = sin theta
//   proj=lambert  disc point (x, y) / sqrt(1 + z): Lambert azimuthal equal area, r = sqrt(1 - z)
//   square=none        the disc inscribed in the square (the corners are stored but unused)
//   square=concentric  Shirley & Chiu's equal-area concentric map
//   square=elliptic    the elliptical grid map of Cigolle et al.
// Square coordinates (a, b) in [-1, 1]^2 map to chart x = a/2 + 1/2, y = b/2 + 1/2.
//
// Reconstruction: bilinear, clamped at the chart border (the horizon, or the unused corners).
// On the sphere the two hemispheres are blended linearly in z over the band |z| < 1/n around the
// horizon, each hemisphere evaluated at the direction clamped to its side: continuous at the
// equator for all six combinations (square=none has no shared border to wrap across).
// Storage: n^2 texels of the upper chart, then (sphere) n^2 of the lower one.
#include <algorithm>
#include <cmath>

#include "grid/chart_atlas.h"
#include "grid/grid_families.h"
#include "grid/grid_model.h"
#include "model/registry.h"

namespace sphc {
namespace {

constexpr int kMaxHemiSize = 4096;
enum class Projection { kPlain, kLambert };
enum class SquareMap { kNone, kConcentric, kElliptic };
const char* name_of(Projection p) { return p == Projection::kPlain ? "plain" : "lambert"; }
const char* name_of(SquareMap s) {
  return s == SquareMap::kNone ? "none" : (s == SquareMap::kConcentric ? "concentric" : "elliptic");
}

// The upper-hemisphere mapping; chart 1 is its mirror image in z.
class HemiMapping final : public ChartMapping {
 public:
  HemiMapping(Projection projection, SquareMap square, bool sphere)
      : projection_(projection), square_(square), sphere_(sphere) {}

  int chart_count() const override { return sphere_ ? 2 : 1; }

  ChartPoint locate(const Vec3& d) const override {
    const int chart = sphere_ && d.z < 0 ? 1 : 0;
    const double z = std::max(0.0, chart == 1 ? -d.z : d.z);  // below the horizon: the horizon
    const double planar = std::sqrt(d.x * d.x + d.y * d.y);  // not hypot: d is a unit vector, and hypot is slow
    // Disc radius of the projection; direction in the plane from (x, y) (or +x at the pole).
    const double r = projection_ == Projection::kPlain ? std::sqrt(std::max(0.0, (1 - z) * (1 + z)))
                                                       : std::sqrt(std::max(0.0, 1 - z));
    const double cx = planar > 0 ? d.x / planar : 1, cy = planar > 0 ? d.y / planar : 0;
    double a = r * cx, b = r * cy;
    if (square_ == SquareMap::kConcentric) {
      // Listing 3 (disc to square, Shirley & Chiu 1997), phi in [-pi/4, 7pi/4).
      double phi = std::atan2(cy, cx);
      if (phi < -kPi / 4) phi += kTwoPi;
      if (phi < kPi / 4) { a = r; b = phi * r * 4 / kPi; }
      else if (phi < 3 * kPi / 4) { b = r; a = (kPi / 2 - phi) * r * 4 / kPi; }
      else if (phi < 5 * kPi / 4) { a = -r; b = (kPi - phi) * r * 4 / kPi; }
      else { b = -r; a = (phi - 3 * kPi / 2) * r * 4 / kPi; }
    } else if (square_ == SquareMap::kElliptic) {
      const double u = a, v = b;
      const double q = 2 + u * u - v * v;
      const double t = std::sqrt(std::max(0.0, q * q - 8 * u * u));
      a = 2 * u / std::sqrt(std::max(1e-300, q + t));
      b = 2 * v / std::sqrt(std::max(1e-300, 4 - q + t));  // 2 - u^2 + v^2 + t
    }
    return {chart, std::clamp(a * 0.5 + 0.5, 0.0, 1.0), std::clamp(b * 0.5 + 0.5, 0.0, 1.0)};
  }

  Vec3 position(int chart, double x, double y) const override {
    const double a = 2 * x - 1, b = 2 * y - 1;
    double u = a, v = b;  // disc point
    if (square_ == SquareMap::kConcentric) {
      // Shirley & Chiu: square to disc.
      double r, phi;
      if (a == 0 && b == 0) { r = 0; phi = 0; }
      else if (std::abs(a) >= std::abs(b)) { r = a; phi = kPi / 4 * (b / a); }
      else { r = b; phi = kPi / 2 - kPi / 4 * (a / b); }
      u = r * std::cos(phi);
      v = r * std::sin(phi);
    } else if (square_ == SquareMap::kElliptic) {
      u = a * std::sqrt(1 - b * b / 2);
      v = b * std::sqrt(1 - a * a / 2);
    }
    double r2 = u * u + v * v;
    if (r2 > 1) {  // outside the disc (square=none corners): the horizon point in that direction
      const double s = 1 / std::sqrt(r2);
      u *= s;
      v *= s;
      r2 = 1;
    }
    Vec3 p;
    if (projection_ == Projection::kPlain) {
      p = Vec3(u, v, std::sqrt(std::max(0.0, 1 - r2)));
    } else {
      const double z = 1 - r2, scale = std::sqrt(1 + z);
      p = Vec3(u * scale, v * scale, z);
    }
    if (chart == 1) p.z = -p.z;
    return normalize(p);
  }

  bool covers(int, double x, double y) const override {
    if (square_ != SquareMap::kNone) return true;
    const double a = 2 * x - 1, b = 2 * y - 1;
    return a * a + b * b <= 1;
  }

 private:
  Projection projection_;
  SquareMap square_;
  bool sphere_;
};

class HemiModel final : public GridModel {
 public:
  HemiModel(ModelContext context, GridFit fit, int size, Projection projection, SquareMap square)
      : GridModel(context, fit),
        size_(size),
        projection_(projection),
        square_(square),
        band_(1.0 / size),
        mapping_(projection, square, context.domain == Domain::kSphere),
        atlas_(mapping_, size, size, ChartBorder::kClamp) {}

  ModelKind kind() const override { return ModelKind::kHemi; }
  std::string spec() const override {
    return std::string("hemi:proj=") + name_of(projection_) + ",square=" + name_of(square_) +
           ",size=" + std::to_string(size_) + ",fit=" + fit_name();
  }
  size_t support_count() const override { return atlas_.texel_count(); }

  int taps(const Vec3& d, Tap* out) const override {
    if (mapping_.chart_count() == 1) return atlas_.taps(d, out);
    LocalPoint p;
    if (local_point(d, &p)) return local_taps(p, out);
    BlendedLocalPoint blended;
    blended_local_point(d, &blended);
    return blended_taps(blended, out);
  }
  // Outside the sphere's blend band the taps are one chart's: its local form; none in the band.
  bool local_point(const Vec3& d, LocalPoint* p) const override {
    if (in_band(d)) return false;
    ChartPoint c = mapping_.locate(d);
    if (mapping_.chart_count() == 2) c.chart = d.z > 0 ? 0 : 1;
    *p = atlas_.local_point(c);
    return true;
  }
  // In the band: the upper chart at the direction clamped to z >= 0, weighted linearly in z, and
  // the lower chart (the mirror image of the upper one) at the direction clamped to z <= 0. The
  // side of the equator is the piece: beyond it one chart's point stays on its horizon.
  bool blended_local_point(const Vec3& d, BlendedLocalPoint* p) const override {
    if (!in_band(d)) return false;
    p->blend = 0.5 + d.z / (2 * band_);  // in (0, 1) in the band
    p->first = atlas_.local_point(mapping_.locate(Vec3(d.x, d.y, std::max(d.z, 0.0))));
    ChartPoint lower = mapping_.locate(Vec3(d.x, d.y, std::min(d.z, 0.0)));
    lower.chart = 1;
    p->second = atlas_.local_point(lower);
    p->piece = d.z > 0 ? 0 : 1;
    return true;
  }
  int local_taps(const LocalPoint& p, Tap* out) const override { return atlas_.local_taps(p, out); }
  // Outside the sphere's blend band the taps are one chart's: its largest tap.
  uint32_t cell(const Vec3& d) const override {
    if (mapping_.chart_count() == 1) return atlas_cell(atlas_, mapping_.locate(d), d);
    if (std::abs(d.z) < 1.0 / size_) return GridModel::cell(d);
    ChartPoint p = mapping_.locate(d);
    p.chart = d.z > 0 ? 0 : 1;
    return atlas_cell(atlas_, p, d);
  }
  Vec3 support_direction(size_t index) const override { return atlas_.texel_direction(index); }
  void write_config(format::ByteWriter& w) const override {
    w.varint(static_cast<uint64_t>(size_));
    w.u8(static_cast<uint8_t>(static_cast<int>(projection_) * 3 + static_cast<int>(square_)));
  }
  nlohmann::json describe() const override {
    auto j = GridModel::describe();
    j["size"] = size_;
    j["proj"] = name_of(projection_);
    j["square"] = name_of(square_);
    const AreaDeviation a = limit_area_deviation(mapping_, domain_solid_angle(context().domain), 128);
    j["area_deviation"] = {a.min, a.max};
    j["area_deviation_resolution"] = "cells of a 128^2 grid (4^2-point quadrature each) per chart";
    return j;
  }

 private:
  // The sphere's blend band |z| < 1/n, where both charts contribute.
  bool in_band(const Vec3& d) const { return mapping_.chart_count() == 2 && std::abs(d.z) < band_; }

  int size_;
  Projection projection_;
  SquareMap square_;
  double band_;  // 1/n
  HemiMapping mapping_;
  TexelAtlas atlas_;
};

}  // namespace

ModelFamily hemi_family() {
  ModelFamily f;
  f.name = "hemi";
  f.kind = ModelKind::kHemi;
  f.summary = "hemispherical projection (plain|lambert) + disc-to-square map, n x n per hemisphere";
  f.section = "3.3";
  f.params = {{"proj", "disc projection", "lambert", {"plain", "lambert"}},
              {"square", "disc to square map", "concentric", {"none", "concentric", "elliptic"}},
              {"size", "n: texels per side and hemisphere (default: the largest that fits)", "", {}},
              grid_fit_param()};
  f.domains = {Domain::kSphere, Domain::kHemisphere};
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const auto proj = params.get_choice("proj", {"plain", "lambert"});
    const auto square = params.get_choice("square", {"none", "concentric", "elliptic"});
    const Projection p = proj && *proj == "plain" ? Projection::kPlain : Projection::kLambert;
    const SquareMap s = !square || *square == "concentric" ? SquareMap::kConcentric
                        : *square == "none"                ? SquareMap::kNone
                                                           : SquareMap::kElliptic;
    const auto size = params.get_int("size", 1, kMaxHemiSize);
    const GridFit fit = read_grid_fit(params);
    if (size) return std::unique_ptr<Model>(std::make_unique<HemiModel>(context, fit, static_cast<int>(*size), p, s));
    if (params.has("size")) return Status::Invalid("hemi: bad size");
    if (context.budget == 0) return Status::Invalid("hemi: give a byte budget (-b) or size=N");
    return largest_within_budget("hemi", 1, kMaxHemiSize, context.budget,
                                 [&](int n) { return std::make_unique<HemiModel>(context, fit, n, p, s); });
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const uint64_t size = config.varint();
    const uint8_t variant = config.u8();
    if (!config.ok()) return config.status();
    if (size < 1 || size > kMaxHemiSize) {
      return Status::Corrupt("hemi: size " + std::to_string(size) + " out of range [1, " +
                             std::to_string(kMaxHemiSize) + "]");
    }
    if (variant >= 6) return Status::Corrupt("hemi: variant " + std::to_string(variant) + " out of range [0, 5]");
    return std::unique_ptr<Model>(std::make_unique<HemiModel>(context, GridFit::kArea, static_cast<int>(size),
                                                              static_cast<Projection>(variant / 3),
                                                              static_cast<SquareMap>(variant % 3)));
  };
  return f;
}

}  // namespace sphc
