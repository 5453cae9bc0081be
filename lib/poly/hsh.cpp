// Hemispherical harmonics (survey Sec. 4.3, Eq. 13; Gautron et al. 2004): the SH polynomials
// at t = 2 cos(theta) - 1, which maps the hemisphere onto the whole of [-1, 1].
//
// Normalization: orthonormal on the hemisphere. This needs K~ = sqrt((2l+1)(l-|m|)! /
// (2 pi (l+|m|)!)), twice the SH factor squared; the survey's Eq. 13 prints 4 pi, which gives
// a squared norm of 1/2 (docs/errata.md). Same phase (Condon-Shortley), index and
// cos/sin convention as sh.cpp.
//
// Evaluation: (1 - t^2)^(m/2) e^(i m phi) = (g (x + iy))^m with g = 2 sqrt(z / (1 + z)), since
// 1 - t^2 = 4 z (1 - z) = g^2 (x^2 + y^2): no division by sin(theta) anywhere.
#include <cmath>

#include "model/registry.h"
#include "poly/basis.h"
#include "poly/legendre.h"
#include "poly/poly_families.h"
#include "poly/poly_model.h"

namespace sphc {
namespace {

constexpr int kMaxHshBands = 128;

class HshBasis final : public Basis {
 public:
  explicit HshBasis(int bands) : bands_(bands), table_(bands, 1.0 / std::sqrt(kTwoPi)) {}
  int bands() const override { return bands_; }
  size_t size() const override { return static_cast<size_t>(bands_) * bands_; }
  int band(size_t i) const override { return static_cast<int>(std::sqrt(static_cast<double>(i))); }
  Domain domain() const override { return Domain::kHemisphere; }
  bool orthonormal() const override { return true; }
  void eval(std::span<const Vec3> dirs, double* values, size_t stride) const override {
    double t[kMaxBatch], x[kMaxBatch], y[kMaxBatch];
    for (size_t k = 0; k < dirs.size(); ++k) {
      const auto h = hemisphere_coordinates(dirs[k]);
      t[k] = 1 - 2 * h.one_minus_z;
      const double g = 2 * std::sqrt(h.z / (1 + h.z));
      x[k] = g * dirs[k].x;
      y[k] = g * dirs[k].y;
    }
    table_.harmonics(dirs.size(), t, x, y, values, stride);
  }

 private:
  int bands_;
  LegendreTable table_;
};

std::unique_ptr<Model> make_model(const ModelContext& context, int bands, PolyFit fit, PolyWindow window) {
  PolySettings s;
  s.kind = ModelKind::kHemisphericalHarmonics;
  s.bands = bands;
  s.window = window;
  s.fit = fit;
  return std::make_unique<PolyModel>(context, std::move(s), make_hsh_basis(bands));
}

}  // namespace

std::unique_ptr<Basis> make_hsh_basis(int bands) { return std::make_unique<HshBasis>(bands); }

ModelFamily hsh_family() {
  ModelFamily f;
  f.name = "hsh";
  f.kind = ModelKind::kHemisphericalHarmonics;
  f.summary = "hemispherical harmonics (shifted SH), n^2 coefficients, hemisphere only";
  f.section = "4.3";
  f.params = poly_params(true);
  f.domains = {Domain::kHemisphere};
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    return create_poly_model(params, context, {ModelKind::kHemisphericalHarmonics, kMaxHshBands}, true,
                             [&](int bands, PolyFit fit, PolyWindow window) {
                               return make_model(context, bands, fit, window);
                             });
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    return decode_poly_model(
        config, context, {ModelKind::kHemisphericalHarmonics, kMaxHshBands},
        [&](int bands, PolyFit fit, PolyWindow window, uint8_t variant) -> Result<std::unique_ptr<Model>> {
          if (context.domain != Domain::kHemisphere) return Status::Corrupt("hsh: blob domain must be hemi");
          if (variant != 0) return Status::Corrupt("hsh: config variant must be 0");
          return make_model(context, bands, fit, window);
        });
  };
  return f;
}

}  // namespace sphc
