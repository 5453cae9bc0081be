// Projection (Eq. 9) by rows for separable bases on equirect targets against the per-texel sum,
// and the equirect rows view of Target it relies on.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "poly/basis.h"
#include "poly/projection.h"
#include "target/target.h"

namespace sphc {
namespace {

// The same functions without the separable shortcut: projection takes the per-texel path.
class PerTexel final : public Basis {
 public:
  explicit PerTexel(std::unique_ptr<Basis> b) : b_(std::move(b)) {}
  int bands() const override { return b_->bands(); }
  size_t size() const override { return b_->size(); }
  int band(size_t i) const override { return b_->band(i); }
  Domain domain() const override { return b_->domain(); }
  bool orthonormal() const override { return b_->orthonormal(); }
  void eval(std::span<const Vec3> dirs, double* values, size_t stride) const override {
    b_->eval(dirs, values, stride);
  }

 private:
  std::unique_ptr<Basis> b_;
};

// Uneven sizes on purpose: a width that is no multiple of the 8 summation lanes, an odd height
// (an equator row), negative texels and an HDR peak.
SphericalImage test_image(int width, int height) {
  SphericalImage img = SphericalImage::equirect(width, height, 3);
  img.fill([](const Vec3& d, float* out) {
    out[0] = static_cast<float>(std::sin(7 * d.x) * std::cos(3 * d.y) + d.z);
    out[1] = static_cast<float>(std::exp(6 * (d.x * 0.6 + d.y * 0.8)) - 2);
    out[2] = static_cast<float>(d.y * d.y - 0.3);
  });
  return img;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

TEST_CASE("SH projection by rows equals the per-texel sum, sphere and hemisphere", "[poly]") {
  const SphericalImage img = test_image(250, 125);
  struct Case {
    Domain domain;
    std::unique_ptr<Basis> (*make)(int);
  };
  auto sh = [](int n) { return make_sh_basis(n); };
  auto odd = [](int n) { return make_sh_parity_basis(n, ShParity::kOdd); };
  auto even = [](int n) { return make_sh_parity_basis(n, ShParity::kEven); };
  const Case cases[] = {{Domain::kSphere, +sh}, {Domain::kHemisphere, +odd}, {Domain::kHemisphere, +even}};
  for (const Case& c : cases) {
    const Target target(img, c.domain);
    REQUIRE(target.equirect_rows() != nullptr);
    for (int bands : {1, 3, 9, 24}) {
      auto basis = c.make(bands);
      REQUIRE(basis->separable());
      const PerTexel per_texel(c.make(bands));
      const std::vector<double> rows = project_onto_basis(*basis, target, 2);
      const std::vector<double> texels = project_onto_basis(per_texel, target, 2);
      REQUIRE(rows.size() == texels.size());
      const double scale = max_abs(texels);
      INFO("domain " << to_string(c.domain) << ", " << bands << " bands, largest coefficient " << scale);
      double worst = 0;
      for (size_t i = 0; i < rows.size(); ++i) worst = std::max(worst, std::abs(rows[i] - texels[i]));
      CHECK(worst <= 1e-12 * scale);
      CHECK(project_onto_basis(*basis, target, 1) == rows);  // any thread count, same bits
    }
  }
}

TEST_CASE("Target: the equirect rows view describes exactly the samples", "[poly]") {
  const SphericalImage img = test_image(64, 33);
  for (Domain domain : {Domain::kSphere, Domain::kHemisphere}) {
    const Target target(img, domain);
    const Target::EquirectRows* rows = target.equirect_rows();
    REQUIRE(rows != nullptr);
    const size_t w = rows->width();
    REQUIRE(w == 64);
    REQUIRE(rows->rows.size() * w == target.size());
    size_t expected_rows = 0;  // rows whose pixels lie in the domain, by the image's own geometry
    for (int j = 0; j < img.height(); ++j) expected_rows += in_domain(domain, img.pixel_direction(img.index(0, 0, j)));
    CHECK(rows->rows.size() == expected_rows);
    CHECK(expected_rows >= (domain == Domain::kSphere ? 33u : 16u));
    size_t mismatches = 0;
    for (size_t r = 0; r < rows->rows.size(); ++r) {
      for (size_t i = 0; i < w; ++i) {
        const size_t s = r * w + i;
        const Vec3 d(rows->sin_theta[r] * rows->cos_phi[i], rows->sin_theta[r] * rows->sin_phi[i], rows->cos_theta[r]);
        const Vec3& t = target.direction(s);
        if (d.x != t.x || d.y != t.y || d.z != t.z || rows->solid_angle[r] != target.solid_angle(s) ||
            target.pixel_index(s) != static_cast<size_t>(rows->rows[r]) * w + i) {
          ++mismatches;
        }
      }
    }
    CHECK(mismatches == 0);
  }
  const SphericalImage cube = SphericalImage::cube(8, 1);
  CHECK(Target(cube, Domain::kSphere).equirect_rows() == nullptr);
}

}  // namespace
}  // namespace sphc
