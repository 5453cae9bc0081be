// The generalized H basis (survey Sec. 4.4, Eq. 14; H4/H6 from Habel and Wimmer 2010): every SH
// function y_l^m shifted individually, P_l^m((1 + s) z - s) with s = sqrt((l - |m|) / l), so
// that its lowest lobe peaks on the horizon.
//
// Normalization: the survey keeps the HSH factor K~. That normalizes H_l^m only where the shift
// is a symmetry of the hemisphere integral, s = 0 (m = +-l, plain SH) and s = 1 (m = 0, HSH);
// for 0 < s < 1 the squared norm differs from 1 (hbasis_survey_norm_squared; docs/errata.md).
// We divide each function by its norm, integrated exactly by Gauss-Legendre in z (the squared
// function is a polynomial of degree 2l in z), so that the basis is normalized. s at l = 0 is
// 0/0 in Eq. 14; H_0^0 is the constant 1 / sqrt(2 pi) whatever s.
//
// Not orthogonal for 3 or more bands (functions sharing m != 0 overlap): always fitted by least
// squares. Evaluation: Qt_l^m at its own argument t = 1 - (1 + s)(1 - z) for every (l, m), O(n^3)
// per direction, with (1 - t^2)^(m/2) e^(i m phi) = (g (x + iy))^m,
// g^2 = (1 + s)(2 - (1 + s)(1 - z)) / (1 + z): no division by sin(theta).
#include <cmath>

#include "model/registry.h"
#include "poly/basis.h"
#include "poly/legendre.h"
#include "poly/poly_families.h"
#include "poly/poly_model.h"
#include "poly/quadrature.h"

namespace sphc {
namespace {

constexpr int kMaxHBands = 32;

double shift(int l, int m) { return l == 0 ? 1.0 : std::sqrt(static_cast<double>(l - std::abs(m)) / l); }

// One H_l^m (m >= 0 gives the cos function, m < 0 the sin one) without the renormalization.
class SurveyH {
 public:
  explicit SurveyH(int bands) : table_(std::max(bands, 1), 1.0 / std::sqrt(kTwoPi)) {}

  // out[k] = the survey's H_l^m at dirs[k].
  void eval(int l, int m, std::span<const Vec3> dirs, double* out) const {
    const int am = std::abs(m);
    const double s = shift(l, m);
    double t[Basis::kMaxBatch] = {}, q[Basis::kMaxBatch];
    double g[Basis::kMaxBatch];
    for (size_t k = 0; k < dirs.size(); ++k) {
      const auto h = hemisphere_coordinates(dirs[k]);
      t[k] = 1 - (1 + s) * h.one_minus_z;
      g[k] = std::sqrt((1 + s) * (2 - (1 + s) * h.one_minus_z) / (1 + h.z));
    }
    table_.single(l, am, dirs.size(), t, q);
    if (am == 0) {
      for (size_t k = 0; k < dirs.size(); ++k) out[k] = q[k];
      return;
    }
    const double sqrt2 = std::sqrt(2.0);
    for (size_t k = 0; k < dirs.size(); ++k) {
      // (g (x + iy))^|m| by repeated complex multiplication: bounded and exact at the pole.
      const double X = g[k] * dirs[k].x, Y = g[k] * dirs[k].y;
      double c = 1, sn = 0;
      for (int j = 0; j < am; ++j) {
        const double c2 = c * X - sn * Y;
        sn = sn * X + c * Y;
        c = c2;
      }
      out[k] = sqrt2 * q[k] * (m > 0 ? c : sn);
    }
  }

  // The squared hemisphere norm: phi integrates cos^2 or sin^2 to pi (times the sqrt(2)^2 of
  // m != 0, giving 2 pi like m = 0); z by Gauss-Legendre with enough nodes to be exact.
  double norm_squared(int l, int m) const {
    const QuadratureRule gl = gauss_legendre(l + 2);
    double sum = 0;
    for (size_t i = 0; i < gl.nodes.size(); ++i) {
      const double z = 0.5 * (gl.nodes[i] + 1);
      const double rho = std::sqrt((1 - z) * (1 + z));
      const Vec3 d{rho, 0, z};  // phi = 0: the cos function at its full amplitude
      double v;
      eval(l, std::abs(m), std::span<const Vec3>(&d, 1), &v);
      sum += 0.5 * gl.weights[i] * v * v;
    }
    return sum * (m == 0 ? kTwoPi : kPi);
  }

 private:
  LegendreTable table_;
};

class HBasis final : public Basis {
 public:
  // `functions` lists the (l, m) pairs in coefficient order.
  HBasis(int bands, std::vector<std::pair<int, int>> functions, bool orthonormal)
      : bands_(bands), functions_(std::move(functions)), orthonormal_(orthonormal), survey_(bands) {
    for (const auto& [l, m] : functions_) scale_.push_back(1 / std::sqrt(survey_.norm_squared(l, m)));
  }
  int bands() const override { return bands_; }
  size_t size() const override { return functions_.size(); }
  int band(size_t i) const override { return functions_[i].first; }
  Domain domain() const override { return Domain::kHemisphere; }
  bool orthonormal() const override { return orthonormal_; }
  void eval(std::span<const Vec3> dirs, double* values, size_t stride) const override {
    for (size_t i = 0; i < functions_.size(); ++i) {
      double* row = values + i * stride;
      survey_.eval(functions_[i].first, functions_[i].second, dirs, row);
      for (size_t k = 0; k < dirs.size(); ++k) row[k] *= scale_[i];
    }
  }

 private:
  int bands_;
  std::vector<std::pair<int, int>> functions_;
  bool orthonormal_;
  SurveyH survey_;
  std::vector<double> scale_;
};

std::vector<std::pair<int, int>> all_functions(int bands) {
  std::vector<std::pair<int, int>> f;
  for (int l = 0; l < bands; ++l) {
    for (int m = -l; m <= l; ++m) f.emplace_back(l, m);
  }
  return f;
}

std::unique_ptr<Model> make_model(const ModelContext& context, int bands, PolyFit fit, PolyWindow window) {
  PolySettings s;
  s.kind = ModelKind::kHBasis;
  s.bands = bands;
  s.window = window;
  s.fit = fit;
  return std::make_unique<PolyModel>(context, std::move(s), make_hbasis(bands));
}

}  // namespace

std::unique_ptr<Basis> make_hbasis(int bands) {
  // Orthogonal (and with the renormalization orthonormal) for H4 = 2 bands only.
  return std::make_unique<HBasis>(bands, all_functions(bands), bands <= 2);
}

std::unique_ptr<Basis> make_h6_basis() {
  return std::make_unique<HBasis>(3, std::vector<std::pair<int, int>>{{0, 0}, {1, -1}, {1, 0}, {1, 1}, {2, -2}, {2, 2}},
                                  true);
}

double hbasis_survey_norm_squared(int l, int m) { return SurveyH(l + 1).norm_squared(l, m); }

ModelFamily hbasis_family() {
  ModelFamily f;
  f.name = "hbasis";
  f.kind = ModelKind::kHBasis;
  f.summary = "generalized H basis (individually shifted SH), n^2 coefficients, least squares, hemisphere only";
  f.section = "4.4";
  f.params = poly_params(false);
  f.domains = {Domain::kHemisphere};
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    return create_poly_model(params, context, {ModelKind::kHBasis, kMaxHBands}, false,
                             [&](int bands, PolyFit fit, PolyWindow window) {
                               return make_model(context, bands, fit, window);
                             });
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    return decode_poly_model(
        config, context, {ModelKind::kHBasis, kMaxHBands},
        [&](int bands, PolyFit fit, PolyWindow window, uint8_t variant) -> Result<std::unique_ptr<Model>> {
          if (context.domain != Domain::kHemisphere) return Status::Corrupt("hbasis: blob domain must be hemi");
          if (variant != 0) return Status::Corrupt("hbasis: config variant must be 0");
          return make_model(context, bands, fit, window);
        });
  };
  return f;
}

}  // namespace sphc
