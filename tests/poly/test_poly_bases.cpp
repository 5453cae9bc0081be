// Orthonormality, closed forms and the survey's statements for every polynomial basis, by
// Gauss-Legendre x trapezoid quadrature (exact for these polynomials), never by pixel sums.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "poly/basis.h"
#include "poly/legendre.h"
#include "poly/quadrature.h"
#include "poly_test_util.h"

namespace sphc {
namespace {

using test::gram;
using test::max_deviation_from_identity;
using test::max_off_diagonal;

// Exact for products of two functions of n bands: degree 2(n-1) in z, frequency 2(n-1) in phi.
SphereQuadrature exact_rule(int bands, Domain domain) { return product_quadrature(bands + 2, 2 * bands + 2, domain); }

TEST_CASE("Gauss-Legendre integrates polynomials of degree 2n-1 exactly", "[poly]") {
  for (int n : {1, 2, 5, 17, 70}) {
    const QuadratureRule r = gauss_legendre(n);
    for (int p = 0; p <= 2 * n - 1; ++p) {
      double s = 0;
      for (int i = 0; i < n; ++i) s += r.weights[i] * std::pow(r.nodes[i], p);
      const double exact = p % 2 == 1 ? 0.0 : 2.0 / (p + 1);
      REQUIRE(s == Approx(exact).margin(1e-14));
    }
  }
}

TEST_CASE("SH is orthonormal on the sphere up to 32 bands (full Gram matrix)", "[poly]") {
  const auto basis = make_sh_basis(32);
  const double dev = max_deviation_from_identity(gram(*basis, exact_rule(32, Domain::kSphere)));
  INFO("max |G - I| = " << dev);
  CHECK(dev < 1e-10);
}

TEST_CASE("SH is orthonormal on the sphere at 64 bands (all same-|m| pairs, random others)", "[poly]") {
  const int bands = 64;
  const auto basis = make_sh_basis(bands);
  const SphereQuadrature q = exact_rule(bands, Domain::kSphere);
  // Points x functions, so that one function's values are contiguous.
  const Eigen::MatrixXd v = test::basis_values(*basis, q.directions).transpose();
  const Eigen::Map<const Eigen::VectorXd> w(q.weights.data(), q.weights.size());
  auto inner = [&](size_t i, size_t j) { return (v.col(i).array() * v.col(j).array() * w.array()).sum(); };
  double dev = 0;
  for (int m = 0; m < bands; ++m) {
    std::vector<size_t> group;
    for (int l = m; l < bands; ++l) {
      group.push_back(sh_index(l, m));
      if (m > 0) group.push_back(sh_index(l, -m));
    }
    Eigen::MatrixXd sub(v.rows(), group.size());
    for (size_t a = 0; a < group.size(); ++a) sub.col(a) = v.col(group[a]);
    const Eigen::MatrixXd g = sub.transpose() * w.asDiagonal() * sub;
    dev = std::max(dev, max_deviation_from_identity(g));
  }
  std::mt19937 rng(7);
  std::uniform_int_distribution<size_t> pick(0, basis->size() - 1);
  for (int k = 0; k < 4000; ++k) {
    const size_t i = pick(rng), j = pick(rng);
    dev = std::max(dev, std::abs(inner(i, j) - (i == j ? 1.0 : 0.0)));
  }
  INFO("max |G - I| = " << dev);
  CHECK(dev < 1e-10);
}

TEST_CASE("hemispherical bases are orthonormal on the hemisphere up to 16 bands", "[poly]") {
  const int bands = 16;
  const SphereQuadrature q = exact_rule(bands + 1, Domain::kHemisphere);
  struct Case {
    const char* name;
    std::unique_ptr<Basis> basis;
  };
  Case cases[] = {{"hsh", make_hsh_basis(bands)},
                  {"zernike", make_zernike_basis(bands)},
                  {"makhotkin ortho", make_makhotkin_basis(bands, true)},
                  {"sh odd extension", make_sh_parity_basis(bands, ShParity::kOdd)},
                  {"sh even extension", make_sh_parity_basis(bands, ShParity::kEven)}};
  for (const auto& c : cases) {
    REQUIRE(c.basis->orthonormal());
    const double dev = max_deviation_from_identity(gram(*c.basis, q));
    INFO(c.name << ": max |G - I| = " << dev);
    CHECK(dev < 1e-10);
  }
}

TEST_CASE("basis sizes and bands", "[poly]") {
  CHECK(make_sh_basis(5)->size() == 25);
  CHECK(make_sh_parity_basis(5, ShParity::kOdd)->size() == 10);
  CHECK(make_sh_parity_basis(5, ShParity::kEven)->size() == 15);
  CHECK(make_zernike_basis(5)->size() == 15);
  CHECK(make_zernike_basis(5)->band(14) == 4);
  CHECK(make_makhotkin_basis(5, false)->size() == 25);
  CHECK(make_hbasis(5)->size() == 25);
  CHECK(make_sh_basis(7)->band(48) == 6);
}

TEST_CASE("H basis: orthogonal for H4 and H6 only, normalized always (survey Sec. 4.4)", "[poly]") {
  const SphereQuadrature q = exact_rule(8, Domain::kHemisphere);
  CHECK(max_deviation_from_identity(gram(*make_hbasis(2), q)) < 1e-10);
  CHECK(max_deviation_from_identity(gram(*make_h6_basis(), q)) < 1e-10);
  for (int bands : {3, 4, 6}) {
    const Eigen::MatrixXd g = gram(*make_hbasis(bands), q);
    INFO("bands " << bands << ": max off-diagonal " << max_off_diagonal(g));
    CHECK(max_off_diagonal(g) > 1e-2);
    CHECK((g.diagonal().array() - 1).abs().maxCoeff() < 1e-10);
  }
  // Within a band the functions stay orthogonal (sin and cos, different m): the overlap of
  // H_2^1 with H_1^1 (shared m, different shift) is what breaks orthogonality.
  const Eigen::MatrixXd g3 = gram(*make_hbasis(3), q);
  CHECK(std::abs(g3(sh_index(2, 1), sh_index(2, -1))) < 1e-12);
  CHECK(std::abs(g3(sh_index(2, 1), sh_index(1, 1))) > 1e-2);
}

TEST_CASE("H basis: the survey's K~ normalizes only the unshifted and fully shifted functions", "[poly]") {
  for (int l = 1; l < 6; ++l) {
    CHECK(hbasis_survey_norm_squared(l, 0) == Approx(1).epsilon(1e-12));  // s = 1: HSH
    CHECK(hbasis_survey_norm_squared(l, l) == Approx(1).epsilon(1e-12));  // s = 0: SH
  }
  // 0 < s < 1: not normalized (recorded in docs/errata.md).
  CHECK(std::abs(hbasis_survey_norm_squared(2, 1) - 1) > 0.05);
}

TEST_CASE("Makhotkin: orthogonal only under the weight 1 + x (survey Sec. 4.6)", "[poly]") {
  const int bands = 8;
  const SphereQuadrature q = exact_rule(bands + 1, Domain::kHemisphere);
  const auto plain = make_makhotkin_basis(bands, false);
  const Eigen::MatrixXd g = gram(*plain, q);
  CHECK(max_off_diagonal(g) > 1e-2);
  CHECK((g.diagonal().array() - 1).abs().maxCoeff() < 1e-10);  // normalized by the integrated C
  // 1 + x = 2 cos(theta).
  const Eigen::MatrixXd gw = gram(*plain, q, [](const Vec3& d) { return 2 * d.z; });
  CHECK(max_off_diagonal(gw) < 1e-10);
}

TEST_CASE("Makhotkin: the corrected recursion matches J_l^m from the explicit Jacobi sum", "[poly]") {
  // P_l^(0,1)(x) = sum_s binom(l, l - s) binom(l + 1, s) ((x - 1)/2)^s ((x + 1)/2)^(l - s),
  // expanded into monomial coefficients, differentiated m times, times (1 - x^2)^(m/2).
  auto binom = [](int n, int k) {
    long double r = 1;
    for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
    return r;
  };
  auto poly_mul = [](const std::vector<long double>& a, const std::vector<long double>& b) {
    std::vector<long double> r(a.size() + b.size() - 1, 0.0L);
    for (size_t i = 0; i < a.size(); ++i) {
      for (size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
    }
    return r;
  };
  for (int l = 0; l < 8; ++l) {
    std::vector<long double> p(l + 1, 0.0L);
    for (int s = 0; s <= l; ++s) {
      std::vector<long double> term{binom(l, l - s) * binom(l + 1, s)};
      for (int k = 0; k < s; ++k) term = poly_mul(term, {-0.5L, 0.5L});
      for (int k = 0; k < l - s; ++k) term = poly_mul(term, {0.5L, 0.5L});
      for (size_t i = 0; i < term.size(); ++i) p[i] += term[i];
    }
    for (int m = 0; m <= l; ++m) {
      std::vector<long double> d = p;
      for (int k = 0; k < m; ++k) {
        for (size_t i = 0; i + 1 < d.size(); ++i) d[i] = d[i + 1] * (i + 1);
        d.pop_back();
      }
      for (double x : {-0.9, -0.3, 0.0, 0.4, 0.95}) {
        long double v = 0;
        for (size_t i = d.size(); i-- > 0;) v = v * x + d[i];
        v *= std::pow((1 - x * x), m / 2.0);
        INFO("l " << l << " m " << m << " x " << x);
        CHECK(makhotkin_j(l, m, x) == Approx(static_cast<double>(v)).epsilon(1e-12).margin(1e-12));
      }
    }
  }
}

TEST_CASE("Makhotkin: the survey's literal recursion, with (1 - x^2)^(m/2), is wrong for m >= 2", "[poly]") {
  // As printed: ... + (a1 / a0) m (1 - x^2)^(m/2) J_{l-1}^{m-1}.
  std::function<double(int, int, double)> literal = [&](int l, int m, double x) -> double {
    if (m < 0 || l < m) return 0;
    if (l == 0) return 1;
    const double a0 = (2.0 * l - 1) * (l + 1), a1 = (2.0 * l - 1) * (2.0 * l + 1), a2 = (l - 1.0) * (2.0 * l + 1);
    return (a1 * x - 1) / a0 * literal(l - 1, m, x) - a2 / a0 * literal(l - 2, m, x) +
           a1 / a0 * m * std::pow(1 - x * x, m / 2.0) * literal(l - 1, m - 1, x);
  };
  // m = 1 coincides (the exponents agree), m = 2 does not.
  CHECK(literal(3, 1, 0.3) == Approx(makhotkin_j(3, 1, 0.3)).epsilon(1e-12));
  CHECK(std::abs(literal(2, 2, 0.3) - makhotkin_j(2, 2, 0.3)) > 1e-2 * std::abs(makhotkin_j(2, 2, 0.3)));
}

TEST_CASE("Makhotkin: normalization C against the survey's table (first 5 bands)", "[poly]") {
  // The survey's C_l^m = sqrt((l + 1) / (q pi)), rows l = 0..4 (Sec. 4.6): the numerical
  // integral of the survey's own definition reproduces every entry.
  struct Entry {
    int l, m;
    double q;
  };
  const Entry table[] = {{0, 0, 2},   {1, 0, 4},   {1, 1, 3},    {2, 0, 6},     {2, 1, 12},
                         {2, 2, 40},  {3, 0, 8},   {3, 1, 30},   {3, 2, 240},   {3, 3, 1260},
                         {4, 0, 10},  {4, 1, 60},  {4, 2, 840},  {4, 3, 10080}, {4, 4, 72576}};
  for (const auto& e : table) {
    const double c = makhotkin_normalization(e.l, e.m);
    INFO("C_" << e.l << "^" << e.m << " = sqrt(" << e.l + 1 << " / (" << (e.l + 1) / (c * c * kPi) << " pi))");
    CHECK(c == Approx(std::sqrt((e.l + 1) / (e.q * kPi))).epsilon(1e-10));
  }
}

TEST_CASE("SH closed forms and the Condon-Shortley phase", "[poly]") {
  const auto basis = make_sh_basis(3);
  const Vec3 d = normalize(Vec3{0.3, -0.5, 0.7});
  double v[9];
  basis->eval(std::span<const Vec3>(&d, 1), v, 1);
  const double k1 = std::sqrt(3 / kFourPi);
  CHECK(v[0] == Approx(1 / std::sqrt(kFourPi)));
  CHECK(v[sh_index(1, -1)] == Approx(-k1 * d.y));
  CHECK(v[sh_index(1, 0)] == Approx(k1 * d.z));
  CHECK(v[sh_index(1, 1)] == Approx(-k1 * d.x));
  CHECK(v[sh_index(2, -2)] == Approx(0.5 * std::sqrt(15 / kPi) * d.x * d.y));
  CHECK(v[sh_index(2, 0)] == Approx(0.25 * std::sqrt(5 / kPi) * (3 * d.z * d.z - 1)));
  CHECK(v[sh_index(2, 2)] == Approx(0.25 * std::sqrt(15 / kPi) * (d.x * d.x - d.y * d.y)));
}

TEST_CASE("SH agrees with std::sph_legendre up to 100 bands, also next to the poles", "[poly]") {
  const int bands = 100;
  const auto basis = make_sh_basis(bands);
  std::vector<double> v(basis->size());
  for (double theta : {1e-12, 0.3, 1.1, kPi / 2, 2.5, kPi - 1e-12}) {
    const double phi = 0.7;
    const Vec3 d = from_spherical(theta, phi);
    basis->eval(std::span<const Vec3>(&d, 1), v.data(), 1);
    for (int l = 0; l < bands; l += 3) {
      for (int m = 0; m <= l; m += 4) {
        const double ref = std::sph_legendre(l, m, theta) * (m == 0 ? 1.0 : std::sqrt(2.0));
        INFO("l " << l << " m " << m << " theta " << theta);
        CHECK(v[sh_index(l, m)] == Approx(ref * std::cos(m * phi)).margin(1e-11));
        if (m > 0) CHECK(v[sh_index(l, -m)] == Approx(ref * std::sin(m * phi)).margin(1e-11));
      }
    }
  }
}

TEST_CASE("every basis is finite and continuous at the poles and the horizon", "[poly]") {
  std::vector<std::unique_ptr<Basis>> bases;
  bases.push_back(make_sh_basis(100));
  bases.push_back(make_hsh_basis(64));
  bases.push_back(make_hbasis(16));
  bases.push_back(make_zernike_basis(100));
  bases.push_back(make_makhotkin_basis(64, false));
  bases.push_back(make_makhotkin_basis(64, true));
  const double e = 1e-12;
  const std::vector<Vec3> dirs = {{0, 0, 1},  {e, 0, std::sqrt(1 - e * e)},   {0, -e, std::sqrt(1 - e * e)},
                                  {0, 0, -1}, {e, e, -std::sqrt(1 - 2 * e * e)}, {1, 0, 0},
                                  {0, 1, 0},  {std::sqrt(0.5), -std::sqrt(0.5), 0}, {0.6, 0, -0.8}};
  for (const auto& b : bases) {
    const Eigen::MatrixXd v = test::basis_values(*b, dirs);
    INFO("basis of " << b->size() << " functions on " << to_string(b->domain()));
    REQUIRE(v.allFinite());
    // 1e-12 off the pole the values equal the pole's (to the scale of the function).
    const double scale = v.cwiseAbs().maxCoeff();
    CHECK((v.col(0) - v.col(1)).cwiseAbs().maxCoeff() < 1e-8 * scale);
    CHECK((v.col(0) - v.col(2)).cwiseAbs().maxCoeff() < 1e-8 * scale);
    if (b->domain() == Domain::kSphere) CHECK((v.col(3) - v.col(4)).cwiseAbs().maxCoeff() < 1e-8 * scale);
  }
}

TEST_CASE("Zernike: the Jacobi recurrence equals the survey's factorial sum (Eq. 16)", "[poly]") {
  const int bands = 12;
  const auto basis = make_zernike_basis(bands);
  const Vec3 d = normalize(Vec3{0.4, 0.25, 0.6});
  std::vector<double> v(basis->size());
  basis->eval(std::span<const Vec3>(&d, 1), v.data(), 1);
  const double r = std::sqrt(1 - d.z), phi = std::atan2(d.y, d.x);
  auto fact = [](int n) { return std::tgamma(n + 1.0); };
  for (int l = 0; l < bands; ++l) {
    for (int m = -l; m <= l; m += 2) {
      const int am = std::abs(m);
      double R = 0;
      for (int k = 0; k <= (l - am) / 2; ++k) {
        R += (k % 2 ? -1 : 1) * fact(l - k) / (fact(k) * fact((l + am) / 2 - k) * fact((l - am) / 2 - k)) *
             std::pow(r, l - 2 * k);
      }
      const double ref = m == 0 ? std::sqrt((l + 1) / kTwoPi) * R
                                : std::sqrt((l + 1) / kPi) * (m > 0 ? std::cos(am * phi) : std::sin(am * phi)) * R;
      // Listing 10's index, read with l for the OCR's "1": (l l -+ m) / 2 + l.
      const size_t index = static_cast<size_t>((l * l + m) / 2 + l);
      INFO("l " << l << " m " << m);
      CHECK(v[index] == Approx(ref).margin(1e-11));
    }
  }
}

TEST_CASE("HSH is SH of 2 cos(theta) - 1 with twice the squared normalization", "[poly]") {
  const auto hsh = make_hsh_basis(6);
  const auto sh = make_sh_basis(6);
  const double z = 0.35, phi = 1.2;
  const Vec3 d = from_spherical(std::acos(z), phi);
  const Vec3 shifted = from_spherical(std::acos(2 * z - 1), phi);
  double a[36], b[36];
  hsh->eval(std::span<const Vec3>(&d, 1), a, 1);
  sh->eval(std::span<const Vec3>(&shifted, 1), b, 1);
  for (int i = 0; i < 36; ++i) CHECK(a[i] == Approx(std::sqrt(2.0) * b[i]).margin(1e-12));
}

TEST_CASE("Lanczos window (Eq. 10)", "[poly]") {
  CHECK(lanczos_window(0, 8) == 1.0);
  CHECK(lanczos_window(4, 8) == Approx(2 / kPi));
  const double last = lanczos_window(7, 8);
  CHECK(last > 0);
  CHECK(last < 0.2);
  for (int l = 1; l < 8; ++l) CHECK(lanczos_window(l, 8) < lanczos_window(l - 1, 8));
}

}  // namespace
}  // namespace sphc
