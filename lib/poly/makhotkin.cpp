// Makhotkin's hemispherical basis (survey Sec. 4.6; Makhotkin 1996) and the survey's
// orthogonalized form (makhotkin:ortho=1).
//
//   M_l^m = C_l^m sin(|m| phi) J_l^|m|(x)   (m > 0),   C_l^m cos(|m| phi) J_l^|m|(x)   (m <= 0),
//   x = 2 cos(theta) - 1, index l (l + 1) + m (the survey's sin/cos assignment, opposite to SH).
//
// J_l(x) = P_l^(0,1)(x) (Jacobi), J_l^m = (1 - x^2)^(m/2) d^m/dx^m J_l. The survey's recursion,
// with its slips corrected (docs/errata.md: the coupling term carries (1 - x^2)^(1/2), not
// ^(m/2), and J_l^m = 0 when l < m OR m < 0):
//   J_l^m = ((a1 x - 1) / a0) J_{l-1}^m - (a2 / a0) J_{l-2}^m + (a1 / a0) m (1 - x^2)^(1/2) J_{l-1}^(m-1)
//   a0 = (2l - 1)(l + 1),  a1 = (2l - 1)(2l + 1),  a2 = (l - 1)(2l + 1),  J_0^0 = 1.
// Unscaled, J_l^m grows like (l+m+1)! / (2^m (l+1)!) (1e105 at l = m = 63) and its square
// overflows near l = 85. We run the same recursion on Jh_l^m = J_l^m / (S_l^m (1 - x^2)^(m/2)),
// S_l^m = (l+m+1)! / (2^m (l+1)!), which is the Jacobi polynomial P_{l-m}^(m,m+1)(x), bounded by
// binom(l, m). The ratios S_{l-1}^m / S_l^m = (l+1)/(l+m+1), S_{l-2}^m / S_l^m = that times
// l/(l+m), S_{l-1}^{m-1} / S_l^m = 2 (l+1) / ((l+m)(l+m+1)) rescale the recursion's terms.
// (1 - x^2)^(m/2) e^(i m phi) = (g (x_d + i y_d))^m, g = 2 sqrt(z / (1 + z)) as for HSH.
//
// Normalization: no closed form for the plain basis (the survey says so); C is integrated by
// Gauss-Legendre in x, exact because (1 - x^2)^m Jh^2 is a polynomial. Orthogonal only under the
// weight 1 + x. The orthogonalized form multiplies by sqrt(1 + x) = sqrt(2 cos(theta)); the
// survey keeps C there, which leaves e.g. M~_1^0 with squared norm 1/2 (docs/errata.md), so it
// gets its own constant, integrated the same way with the weight 1 + x.
#include <cmath>

#include "model/registry.h"
#include "poly/basis.h"
#include "poly/legendre.h"
#include "poly/poly_families.h"
#include "poly/poly_model.h"
#include "poly/quadrature.h"

namespace sphc {
namespace {

constexpr int kMaxMakhotkinBands = 64;

// The scaled recursion Jh_l^m = (A x + B) Jh_{l-1}^m - C Jh_{l-2}^m + D Jh_{l-1}^{m-1}.
class JacobiRecursion {
 public:
  explicit JacobiRecursion(int bands) : bands_(bands), coef_(static_cast<size_t>(bands) * bands) {
    for (int l = 1; l < bands; ++l) {
      const double a0 = (2.0 * l - 1) * (l + 1), a1 = (2.0 * l - 1) * (2.0 * l + 1), a2 = (l - 1.0) * (2.0 * l + 1);
      for (int m = 0; m <= l; ++m) {
        const double r1 = (l + 1.0) / (l + m + 1.0);
        const double r2 = r1 * l / (l + m);
        const double r3 = 2.0 * (l + 1) / ((l + m) * (l + m + 1.0));
        coef_[sh_index(l, m)] = {a1 / a0 * r1, -r1 / a0, a2 / a0 * r2, a1 / a0 * m * r3};
      }
    }
  }
  int bands() const { return bands_; }

  // Jh_l^m(x[k]) for every l < bands, 0 <= m <= l, k < count, into out[sh_index(l, m) * stride + k].
  void run(size_t count, const double* x, double* out, size_t stride) const {
    for (size_t k = 0; k < count; ++k) out[k] = 1;  // Jh_0^0
    for (int l = 1; l < bands_; ++l) {
      for (int m = 0; m <= l; ++m) {
        const Coef& c = coef_[sh_index(l, m)];
        double* row = out + sh_index(l, m) * stride;
        const double* prev = m <= l - 1 ? out + sh_index(l - 1, m) * stride : nullptr;
        const double* prev2 = m <= l - 2 ? out + sh_index(l - 2, m) * stride : nullptr;
        const double* lower = m >= 1 ? out + sh_index(l - 1, m - 1) * stride : nullptr;
        for (size_t k = 0; k < count; ++k) {
          double v = 0;
          if (prev) v += (c.a * x[k] + c.b) * prev[k];
          if (prev2) v -= c.c * prev2[k];
          if (lower) v += c.d * lower[k];
          row[k] = v;
        }
      }
    }
  }

  // Jh_l^m at one x (scalar convenience for normalization and tests).
  double at(int l, int m, double x) const {
    std::vector<double> all(static_cast<size_t>(bands_) * bands_);
    run(1, &x, all.data(), 1);
    return all[sh_index(l, m)];
  }

 private:
  struct Coef {
    double a = 0, b = 0, c = 0, d = 0;
  };
  int bands_;
  std::vector<Coef> coef_;
};

// S_l^m = (l+m+1)! / (2^m (l+1)!).
double scale_s(int l, int m) {
  double s = 1;
  for (int j = l + 2; j <= l + m + 1; ++j) s *= j / 2.0;
  return s;
}

// 1 / sqrt(int_hemi (Jh u^m phi-part)^2 [(1 + x)] dω), u^2 = 1 - x^2, for every (l, m >= 0).
std::vector<double> normalization(const JacobiRecursion& rec, bool weighted) {
  const int bands = rec.bands();
  const QuadratureRule gl = gauss_legendre(bands + 2);
  std::vector<double> integral(static_cast<size_t>(bands) * bands, 0.0);
  std::vector<double> jh(static_cast<size_t>(bands) * bands);
  for (size_t i = 0; i < gl.nodes.size(); ++i) {
    const double x = gl.nodes[i];
    rec.run(1, &x, jh.data(), 1);
    const double u2 = (1 - x) * (1 + x);
    for (int l = 0; l < bands; ++l) {
      double u2m = 1;
      for (int m = 0; m <= l; ++m) {
        const double v = jh[sh_index(l, m)];
        // dz = dx / 2 on the hemisphere.
        integral[sh_index(l, m)] += 0.5 * gl.weights[i] * v * v * u2m * (weighted ? 1 + x : 1.0);
        u2m *= u2;
      }
    }
  }
  std::vector<double> c(integral.size(), 0.0);
  for (int l = 0; l < bands; ++l) {
    for (int m = 0; m <= l; ++m) c[sh_index(l, m)] = 1 / std::sqrt(integral[sh_index(l, m)] * (m == 0 ? kTwoPi : kPi));
  }
  return c;
}

class MakhotkinBasis final : public Basis {
 public:
  MakhotkinBasis(int bands, bool ortho)
      : bands_(bands), ortho_(ortho), recursion_(bands), norm_(normalization(recursion_, ortho)) {}
  int bands() const override { return bands_; }
  size_t size() const override { return static_cast<size_t>(bands_) * bands_; }
  int band(size_t i) const override { return static_cast<int>(std::sqrt(static_cast<double>(i))); }
  Domain domain() const override { return Domain::kHemisphere; }
  bool orthonormal() const override { return ortho_; }

  void eval(std::span<const Vec3> dirs, double* values, size_t stride) const override {
    const size_t count = dirs.size();
    double x[kMaxBatch], X[kMaxBatch], Y[kMaxBatch], cos_m[kMaxBatch], sin_m[kMaxBatch], weight[kMaxBatch];
    for (size_t k = 0; k < count; ++k) {
      const auto h = hemisphere_coordinates(dirs[k]);
      x[k] = 1 - 2 * h.one_minus_z;
      const double g = 2 * std::sqrt(h.z / (1 + h.z));
      X[k] = g * dirs[k].x;
      Y[k] = g * dirs[k].y;
      weight[k] = ortho_ ? std::sqrt(2 * h.z) : 1.0;  // sqrt(1 + x)
      cos_m[k] = 1;
      sin_m[k] = 0;
    }
    // The m >= 0 polynomials go to the m >= 0 rows; the m < 0 rows are filled from them below.
    recursion_.run(count, x, values, stride);
    for (int m = 0; m < bands_; ++m) {
      if (m > 0) {
        for (size_t k = 0; k < count; ++k) {
          const double c = cos_m[k] * X[k] - sin_m[k] * Y[k];
          sin_m[k] = sin_m[k] * X[k] + cos_m[k] * Y[k];
          cos_m[k] = c;
        }
      }
      for (int l = m; l < bands_; ++l) {
        const double n = norm_[sh_index(l, m)];
        double* pos = values + sh_index(l, m) * stride;
        if (m == 0) {
          for (size_t k = 0; k < count; ++k) pos[k] *= n * weight[k];
          continue;
        }
        double* neg = values + sh_index(l, -m) * stride;
        for (size_t k = 0; k < count; ++k) {
          const double p = n * weight[k] * pos[k];
          neg[k] = p * cos_m[k];
          pos[k] = p * sin_m[k];
        }
      }
    }
  }

  const JacobiRecursion& recursion() const { return recursion_; }
  double norm(int l, int m) const { return norm_[sh_index(l, m)]; }

 private:
  int bands_;
  bool ortho_;
  JacobiRecursion recursion_;
  std::vector<double> norm_;
};

std::unique_ptr<Model> make_model(const ModelContext& context, int bands, PolyFit fit, PolyWindow window, bool ortho) {
  PolySettings s;
  s.kind = ModelKind::kMakhotkin;
  s.bands = bands;
  s.window = window;
  s.fit = fit;
  s.variant = ortho ? 1 : 0;
  s.variant_spec = ortho ? ",ortho=1" : ",ortho=0";
  s.variant_name = ortho ? "orthogonalized (times sqrt(1 + x))" : "original";
  return std::make_unique<PolyModel>(context, std::move(s), make_makhotkin_basis(bands, ortho));
}

}  // namespace

std::unique_ptr<Basis> make_makhotkin_basis(int bands, bool ortho) {
  return std::make_unique<MakhotkinBasis>(bands, ortho);
}

double makhotkin_j(int l, int m, double x) {
  if (m < 0 || l < m) return 0;
  const double u = std::sqrt((1 - x) * (1 + x));
  return scale_s(l, m) * std::pow(u, m) * JacobiRecursion(l + 1).at(l, m, x);
}

double makhotkin_normalization(int l, int m) {
  const JacobiRecursion rec(l + 1);
  return normalization(rec, false)[sh_index(l, m)] / scale_s(l, m);
}

ModelFamily makhotkin_family() {
  ModelFamily f;
  f.name = "makhotkin";
  f.kind = ModelKind::kMakhotkin;
  f.summary = "Makhotkin's hemispherical basis (ortho=1: the survey's orthogonalized form), n^2 coefficients";
  f.section = "4.6";
  f.params = poly_params(true);
  f.params.push_back({"ortho", "1: times sqrt(1 + x), orthonormal (projection); 0: original, least squares", "0",
                      {"0", "1"}});
  f.domains = {Domain::kHemisphere};
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const bool ortho = params.get_bool("ortho").value_or(false);
    return create_poly_model(params, context, {ModelKind::kMakhotkin, kMaxMakhotkinBands}, ortho,
                             [&](int bands, PolyFit fit, PolyWindow window) {
                               return make_model(context, bands, fit, window, ortho);
                             });
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    return decode_poly_model(
        config, context, {ModelKind::kMakhotkin, kMaxMakhotkinBands},
        [&](int bands, PolyFit fit, PolyWindow window, uint8_t variant) -> Result<std::unique_ptr<Model>> {
          if (context.domain != Domain::kHemisphere) return Status::Corrupt("makhotkin: blob domain must be hemi");
          if (variant > 1) return Status::Corrupt("makhotkin: config variant (ortho) must be 0 or 1");
          return make_model(context, bands, fit, window, variant == 1);
        });
  };
  return f;
}

}  // namespace sphc
