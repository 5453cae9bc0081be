// Zernike polynomials on the hemisphere (survey Sec. 4.5, Eq. 15-16; Koenderink et al. 1996).
//
// The disc radius is r = sqrt(2) sin(theta / 2) = sqrt(1 - cos(theta)) (Eq. 15), which maps the
// hemisphere's solid angle onto twice the disc's area element: dω = dz dphi = 2 r dr dphi.
// With int_0^1 R_l^m R_l'^m r dr = δ / (2 (l + 1)) the survey's factors sqrt((l + 1) / pi)
// (m != 0) and sqrt((l + 1) / (2 pi)) (m = 0) make the basis orthonormal on the hemisphere.
// Band l holds m = -l, -l + 2, ..., l; n bands give n (n + 1) / 2 functions; coefficient index
// j = (l (l + 2) + m) / 2 (ANSI). m > 0 uses cos(m phi), m < 0 sin(|m| phi).
//
// R_l^m is not evaluated by Eq. 16's factorial sum (it cancels catastrophically and overflows
// for large l) but as R_l^m(r) = r^m P_k^(0,m)(2 r^2 - 1), k = (l - m) / 2, with the three-term
// recurrence of the Jacobi polynomials (alpha = 0, beta = m):
//   2k (k+m) (2k+m-2) P_k = (2k+m-1) ((2k+m)(2k+m-2) t - m^2) P_{k-1} - 2 (k-1)(k+m-1)(2k+m) P_{k-2}
// and r^m e^(i m phi) = ((x + iy) / sqrt(1 + z))^m: no trigonometry, no division by sin(theta).
#include <cmath>

#include "model/registry.h"
#include "poly/basis.h"
#include "poly/poly_families.h"
#include "poly/poly_model.h"

namespace sphc {
namespace {

constexpr int kMaxZernikeBands = 128;

size_t zernike_index(int l, int m) { return static_cast<size_t>(l * (l + 2) + m) / 2; }

class ZernikeBasis final : public Basis {
 public:
  explicit ZernikeBasis(int bands) : bands_(bands) {
    for (int l = 0; l < bands; ++l) {
      for (int m = -l; m <= l; m += 2) band_.push_back(l);
    }
    // Recurrence coefficients per (m, k): P_k = (A t + B) P_{k-1} - C P_{k-2}, k >= 2.
    coef_.resize(static_cast<size_t>(bands) * bands);
    for (int m = 0; m < bands; ++m) {
      for (int k = 2; 2 * k + m < bands; ++k) {
        const double d = 2.0 * k * (k + m) * (2.0 * k + m - 2);
        const double e = 2.0 * k + m - 1;
        coef_[m * bands + k] = {e * (2.0 * k + m) * (2.0 * k + m - 2) / d, -e * m * m / d,
                                2.0 * (k - 1) * (k + m - 1) * (2.0 * k + m) / d};
      }
    }
  }
  int bands() const override { return bands_; }
  size_t size() const override { return band_.size(); }
  int band(size_t i) const override { return band_[i]; }
  Domain domain() const override { return Domain::kHemisphere; }
  bool orthonormal() const override { return true; }

  void eval(std::span<const Vec3> dirs, double* values, size_t stride) const override {
    const size_t count = dirs.size();
    double t[kMaxBatch], X[kMaxBatch], Y[kMaxBatch], cos_m[kMaxBatch], sin_m[kMaxBatch];
    double p0[kMaxBatch], p1[kMaxBatch];
    for (size_t k = 0; k < count; ++k) {
      const auto h = hemisphere_coordinates(dirs[k]);
      t[k] = 2 * h.one_minus_z - 1;  // 2 r^2 - 1
      const double scale = 1 / std::sqrt(1 + h.z);
      X[k] = dirs[k].x * scale;
      Y[k] = dirs[k].y * scale;
      cos_m[k] = 1;
      sin_m[k] = 0;
    }
    for (int m = 0; m < bands_; ++m) {
      if (m > 0) {
        for (size_t k = 0; k < count; ++k) {
          const double c = cos_m[k] * X[k] - sin_m[k] * Y[k];
          sin_m[k] = sin_m[k] * X[k] + cos_m[k] * Y[k];
          cos_m[k] = c;
        }
      }
      auto emit = [&](int l, const double* p) {
        if (m == 0) {
          const double norm = std::sqrt((l + 1) / kTwoPi);
          double* row = values + zernike_index(l, 0) * stride;
          for (size_t k = 0; k < count; ++k) row[k] = norm * p[k];
        } else {
          const double norm = std::sqrt((l + 1) / kPi);
          double* cos_row = values + zernike_index(l, m) * stride;
          double* sin_row = values + zernike_index(l, -m) * stride;
          for (size_t k = 0; k < count; ++k) {
            cos_row[k] = norm * p[k] * cos_m[k];
            sin_row[k] = norm * p[k] * sin_m[k];
          }
        }
      };
      for (size_t k = 0; k < count; ++k) p0[k] = 1;
      emit(m, p0);
      if (m + 2 >= bands_) continue;
      // P_1^(0,m)(t) = 1 + (m + 2)(t - 1) / 2.
      for (size_t k = 0; k < count; ++k) p1[k] = 1 + 0.5 * (m + 2) * (t[k] - 1);
      emit(m + 2, p1);
      for (int kk = 2; 2 * kk + m < bands_; ++kk) {
        const Coef& c = coef_[m * bands_ + kk];
        for (size_t k = 0; k < count; ++k) {
          const double p2 = (c.a * t[k] + c.b) * p1[k] - c.c * p0[k];
          p0[k] = p1[k];
          p1[k] = p2;
        }
        emit(m + 2 * kk, p1);
      }
    }
  }

 private:
  struct Coef {
    double a = 0, b = 0, c = 0;
  };
  int bands_;
  std::vector<int> band_;
  std::vector<Coef> coef_;
};

std::unique_ptr<Model> make_model(const ModelContext& context, int bands, PolyFit fit, PolyWindow window) {
  PolySettings s;
  s.kind = ModelKind::kZernike;
  s.bands = bands;
  s.window = window;
  s.fit = fit;
  return std::make_unique<PolyModel>(context, std::move(s), make_zernike_basis(bands));
}

}  // namespace

std::unique_ptr<Basis> make_zernike_basis(int bands) { return std::make_unique<ZernikeBasis>(bands); }

ModelFamily zernike_family() {
  ModelFamily f;
  f.name = "zernike";
  f.kind = ModelKind::kZernike;
  f.summary = "Zernike polynomials mapped to the hemisphere, n (n + 1) / 2 coefficients, hemisphere only";
  f.section = "4.5";
  f.params = poly_params(true);
  f.domains = {Domain::kHemisphere};
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    return create_poly_model(params, context, {ModelKind::kZernike, kMaxZernikeBands}, true,
                             [&](int bands, PolyFit fit, PolyWindow window) {
                               return make_model(context, bands, fit, window);
                             });
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    return decode_poly_model(
        config, context, {ModelKind::kZernike, kMaxZernikeBands},
        [&](int bands, PolyFit fit, PolyWindow window, uint8_t variant) -> Result<std::unique_ptr<Model>> {
          if (context.domain != Domain::kHemisphere) return Status::Corrupt("zernike: blob domain must be hemi");
          if (variant != 0) return Status::Corrupt("zernike: config variant must be 0");
          return make_model(context, bands, fit, window);
        });
  };
  return f;
}

}  // namespace sphc
