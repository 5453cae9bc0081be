// Real spherical harmonics (survey Sec. 4.2, Eq. 11-12).
//
// Normalization: orthonormal on the sphere, int y_i y_j dω = δ_ij ("4 pi / orthonormal", as in
// Sloan 2008 and the survey's K_l^m). Sign: the Condon-Shortley phase (-1)^m is included, as in
// the survey's Eq. 12a, so y_1^1 = -sqrt(3 / (4 pi)) x, y_1^-1 = -sqrt(3 / (4 pi)) y,
// y_1^0 = sqrt(3 / (4 pi)) z. m > 0 uses cos(m phi), m < 0 sin(|m| phi), phi = atan2(y, x).
// Index i = l (l + 1) + m. Evaluation: poly/legendre.h (no factorials, no division by sin theta).
//
// On the hemisphere (z >= 0), hemi=odd|even|lsq:
//   odd   the survey's extension f(pi - theta, phi) = -f(theta, phi): only l + m odd survive, and
//         sqrt(2) y_l^m of those is orthonormal on the hemisphere; n (n - 1) / 2 coefficients;
//         forces f = 0 on the horizon.
//   even  f(pi - theta, phi) = +f: l + m even, n (n + 1) / 2 coefficients; free horizon.
//   lsq   all n^2 functions, fitted by least squares over the hemisphere's samples.
// The measured comparison is in docs/poly.md; the default is the best of them there.
#include <algorithm>
#include <cmath>

#include "model/registry.h"
#include "poly/basis.h"
#include "poly/legendre.h"
#include "poly/poly_families.h"
#include "poly/poly_model.h"

namespace sphc {
namespace {

constexpr int kMaxShBands = 256;
constexpr int kMaxShLeastSquaresBands = 64;

class ShBasis final : public Basis {
 public:
  explicit ShBasis(int bands, Domain domain = Domain::kSphere)
      : bands_(bands), domain_(domain), table_(bands, 1.0 / std::sqrt(kFourPi)) {}
  int bands() const override { return bands_; }
  size_t size() const override { return static_cast<size_t>(bands_) * bands_; }
  int band(size_t i) const override { return static_cast<int>(std::sqrt(static_cast<double>(i))); }
  Domain domain() const override { return domain_; }
  bool orthonormal() const override { return domain_ == Domain::kSphere; }
  void eval(std::span<const Vec3> dirs, double* values, size_t stride) const override {
    double t[kMaxBatch], x[kMaxBatch], y[kMaxBatch];
    for (size_t k = 0; k < dirs.size(); ++k) t[k] = dirs[k].z, x[k] = dirs[k].x, y[k] = dirs[k].y;
    table_.harmonics(dirs.size(), t, x, y, values, stride);
  }
  // y_l^m = sqrt(2) Qt_l^|m|(t) sin^|m|(theta) {cos, sin}(|m| phi) (m != 0): the polar part is the
  // harmonic at phi = 0 (X + iY = sin theta), where the m < 0 rows vanish and take the m > 0 ones.
  bool separable() const override { return true; }
  int azimuthal_order(size_t i) const override {
    const int l = band(i);
    return static_cast<int>(i) - l * (l + 1);
  }
  void eval_polar(size_t count, const double* t, const double* s, double* values, size_t stride) const override {
    const double zero[kMaxBatch] = {};
    table_.harmonics(count, t, s, zero, values, stride);
    for (int l = 1; l < bands_; ++l) {
      for (int m = 1; m <= l; ++m) {
        const double* src = values + sh_index(l, m) * stride;
        std::copy(src, src + count, values + sh_index(l, -m) * stride);
      }
    }
  }

 private:
  int bands_;
  Domain domain_;
  LegendreTable table_;
};

// sqrt(2) y_l^m for the l + m of one parity, in SH order.
class ShParityBasis final : public Basis {
 public:
  ShParityBasis(int bands, ShParity parity) : full_(bands), parity_(parity) {
    for (int l = 0; l < bands; ++l) {
      for (int m = -l; m <= l; ++m) {
        const bool odd = ((l + m) & 1) != 0;
        if (odd == (parity == ShParity::kOdd)) {
          kept_.push_back(sh_index(l, m));
          band_.push_back(l);
        }
      }
    }
  }
  int bands() const override { return full_.bands(); }
  size_t size() const override { return kept_.size(); }
  int band(size_t i) const override { return band_[i]; }
  Domain domain() const override { return Domain::kHemisphere; }
  bool orthonormal() const override { return true; }
  void eval(std::span<const Vec3> dirs, double* values, size_t stride) const override {
    thread_local std::vector<double> all;
    all.resize(std::max(all.size(), full_.size() * kMaxBatch));
    full_.eval(dirs, all.data(), kMaxBatch);
    const double sqrt2 = std::sqrt(2.0);
    for (size_t i = 0; i < kept_.size(); ++i) {
      const double* src = all.data() + kept_[i] * kMaxBatch;
      double* dst = values + i * stride;
      for (size_t k = 0; k < dirs.size(); ++k) dst[k] = sqrt2 * src[k];
    }
  }
  bool separable() const override { return true; }
  int azimuthal_order(size_t i) const override { return full_.azimuthal_order(kept_[i]); }
  void eval_polar(size_t count, const double* t, const double* s, double* values, size_t stride) const override {
    thread_local std::vector<double> all;
    all.resize(std::max(all.size(), full_.size() * kMaxBatch));
    full_.eval_polar(count, t, s, all.data(), kMaxBatch);
    const double sqrt2 = std::sqrt(2.0);
    for (size_t i = 0; i < kept_.size(); ++i) {
      const double* src = all.data() + kept_[i] * kMaxBatch;
      double* dst = values + i * stride;
      for (size_t k = 0; k < count; ++k) dst[k] = sqrt2 * src[k];
    }
  }

 private:
  ShBasis full_;
  ShParity parity_;
  std::vector<size_t> kept_;
  std::vector<int> band_;
};

enum ShVariant : uint8_t { kSphere = 0, kHemiOdd = 1, kHemiEven = 2, kHemiLsq = 3 };

const char* variant_key(uint8_t v) {
  switch (v) {
    case kHemiOdd: return "odd";
    case kHemiEven: return "even";
    case kHemiLsq: return "lsq";
    default: return "";
  }
}

std::unique_ptr<Basis> basis_for(int bands, uint8_t variant) {
  switch (variant) {
    case kHemiOdd: return make_sh_parity_basis(bands, ShParity::kOdd);
    case kHemiEven: return make_sh_parity_basis(bands, ShParity::kEven);
    case kHemiLsq: return make_sh_on_hemisphere_basis(bands);
    default: return make_sh_basis(bands);
  }
}

std::unique_ptr<Model> make_sh_model(const ModelContext& context, int bands, PolyFit fit, PolyWindow window,
                                     uint8_t variant) {
  PolySettings s;
  s.kind = ModelKind::kSphericalHarmonics;
  s.bands = bands;
  s.window = window;
  s.fit = fit;
  s.variant = variant;
  if (variant != kSphere) {
    s.variant_spec = std::string(",hemi=") + variant_key(variant);
    s.variant_name = std::string(variant_key(variant)) + (variant == kHemiLsq ? " (all n^2, least squares)" : " extension");
  }
  return std::make_unique<PolyModel>(context, std::move(s), basis_for(bands, variant));
}

}  // namespace

std::unique_ptr<Basis> make_sh_basis(int bands) { return std::make_unique<ShBasis>(bands); }
std::unique_ptr<Basis> make_sh_parity_basis(int bands, ShParity parity) {
  return std::make_unique<ShParityBasis>(bands, parity);
}
std::unique_ptr<Basis> make_sh_on_hemisphere_basis(int bands) {
  return std::make_unique<ShBasis>(bands, Domain::kHemisphere);
}

ModelFamily sh_family() {
  ModelFamily f;
  f.name = "sh";
  f.kind = ModelKind::kSphericalHarmonics;
  f.summary = "real spherical harmonics, n^2 coefficients (hemisphere: odd/even extension or least squares)";
  f.section = "4.2";
  f.params = poly_params(true);
  f.params.push_back({"hemi",
                      "hemisphere domain only: odd = survey's extension f(pi-theta) = -f, even = f(pi-theta) = f, "
                      "lsq = all n^2 by least squares",
                      kShDefaultHemi, {"odd", "even", "lsq"}});
  f.domains = {Domain::kSphere, Domain::kHemisphere};
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    uint8_t variant = kSphere;
    const auto hemi = params.get_choice("hemi", {"odd", "even", "lsq"});
    if (context.domain == Domain::kHemisphere) {
      const std::string choice = hemi ? *hemi : kShDefaultHemi;
      variant = choice == "odd" ? kHemiOdd : choice == "even" ? kHemiEven : kHemiLsq;
    }
    const int max_bands = variant == kHemiLsq ? kMaxShLeastSquaresBands : kMaxShBands;
    auto model = create_poly_model(params, context, {ModelKind::kSphericalHarmonics, max_bands}, variant != kHemiLsq,
                                   [&](int bands, PolyFit fit, PolyWindow window) {
                                     return make_sh_model(context, bands, fit, window, variant);
                                   });
    // Checked after every key is read, so that this, not "unknown parameter", is reported.
    if (context.domain == Domain::kSphere && params.has("hemi")) {
      return Status::Invalid("sh: hemi= applies to the hemisphere domain only");
    }
    return model;
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    return decode_poly_model(
        config, context, {ModelKind::kSphericalHarmonics, kMaxShBands},
        [&](int bands, PolyFit fit, PolyWindow window, uint8_t variant) -> Result<std::unique_ptr<Model>> {
          const bool hemi = context.domain == Domain::kHemisphere;
          if (variant > kHemiLsq || (variant == kSphere) == hemi) {
            return Status::Corrupt("sh: variant " + std::to_string(variant) + " does not match the " +
                                   std::string(to_string(context.domain)) + " domain");
          }
          if (variant == kHemiLsq && bands > kMaxShLeastSquaresBands) {
            return Status::Corrupt("sh: hemi=lsq band count " + std::to_string(bands) + " over " +
                                   std::to_string(kMaxShLeastSquaresBands));
          }
          return make_sh_model(context, bands, fit, window, variant);
        });
  };
  return f;
}

}  // namespace sphc
