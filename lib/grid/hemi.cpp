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
#include <array>
#include <cmath>
#include <numbers>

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

// atan(t) for |t| <= 1 within about an ulp, at a fraction of std::atan2's cost (locate() runs
// once per lattice point of the least-squares walk): atan(c) + atan((t - c) / (1 + t c)) about
// the nearest c = k/16, whose series converges fast, |(t - c) / (1 + t c)| <= 1/32.
double atan_unit(double t) {
  constexpr int kAnchors = 16;
  static const std::array<double, kAnchors + 1> anchor = [] {
    std::array<double, kAnchors + 1> a;
    for (int k = 0; k <= kAnchors; ++k) a[k] = std::atan(static_cast<double>(k) / kAnchors);
    return a;
  }();
  const double at = std::abs(t);
  const int k = static_cast<int>(at * kAnchors + 0.5);
  const double c = static_cast<double>(k) / kAnchors;
  const double u = (at - c) / (1 + at * c), u2 = u * u;
  // u - u^3/3 + ... + u^13/13: the next term is below 2^-70 of u.
  const double series = -1.0 / 3 + u2 * (1.0 / 5 + u2 * (-1.0 / 7 + u2 * (1.0 / 9 + u2 * (-1.0 / 11 + u2 / 13))));
  const double result = anchor[k] + (u + u * u2 * series);
  return t < 0 ? -result : result;
}

// Shirley & Chiu's disc-to-square map (Listing 3) of the disc point at radius r in the direction
// (x, y) != 0: the square's side nearest the direction, at the angle from that side's axis
// (at most pi/4 either way) times r 4/pi along it.
void concentric_square(double x, double y, double r, double* a, double* b) {
  const double scale = r * 4 / kPi;
  if (std::abs(x) >= std::abs(y)) {
    const double side = x > 0 ? 1 : -1;
    *a = side * r;
    *b = side * scale * atan_unit(y / x);
  } else {
    const double side = y > 0 ? 1 : -1;
    *b = side * r;
    *a = side * scale * atan_unit(x / y);
  }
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
    // Disc radius of the projection, squared; the direction in the plane is (x, y)'s (+x at the
    // pole). The planar length is not taken from z: below the horizon d is clamped, not unit.
    const double r2 = projection_ == Projection::kPlain ? std::max(0.0, (1 - z) * (1 + z)) : std::max(0.0, 1 - z);
    const double planar2 = d.x * d.x + d.y * d.y;
    double a, b;
    if (square_ == SquareMap::kConcentric) {
      concentric_square(planar2 > 0 ? d.x : 1, d.y, std::sqrt(r2), &a, &b);
    } else {
      const double scale = planar2 > 0 ? std::sqrt(r2 / planar2) : 0;
      a = planar2 > 0 ? d.x * scale : std::sqrt(r2);
      b = d.y * scale;
      if (square_ == SquareMap::kElliptic) {
        // The inverse of the elliptical grid map (Fong 2015): four independent square roots,
        // shorter than the chain of a root of a root and a division.
        const double u = a, v = b, w = u * u - v * v, s = 2 * std::numbers::sqrt2;
        a = 0.5 * (std::sqrt(std::max(0.0, 2 + w + s * u)) - std::sqrt(std::max(0.0, 2 + w - s * u)));
        b = 0.5 * (std::sqrt(std::max(0.0, 2 - w + s * v)) - std::sqrt(std::max(0.0, 2 - w - s * v)));
      }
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
  const ChartGrid* chart_grid() const override { return &grid_; }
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
  AtlasChartGrid grid_{atlas_};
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
