// The poly families through the model interface: fitting, windows, hard inputs, storage,
// domains, budgets and blob round trips.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "codec/codec.h"
#include "codec/encode.h"
#include "model/registry.h"
#include "poly/basis.h"
#include "poly/legendre.h"
#include "poly/poly_model.h"
#include "poly_test_util.h"
#include "target/target.h"

namespace sphc {
namespace {

std::unique_ptr<Model> create(const std::string& spec, Domain domain = Domain::kSphere, int channels = 1,
                              size_t budget = 0, Precision precision = Precision::kF32) {
  ModelContext c;
  c.domain = domain;
  c.channels = channels;
  c.budget = budget;
  c.precision = precision;
  auto m = Registry::instance().create(spec, c);
  INFO(spec << ": " << m.status().message());
  REQUIRE(m.ok());
  return std::move(m.value());
}

const PolyModel& poly(const Model& m) { return dynamic_cast<const PolyModel&>(m); }

// A random band-limited SH function with the given bands, as coefficients.
std::vector<double> random_coefficients(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::vector<double> c(n);
  for (auto& v : c) v = g(rng);
  return c;
}

SphericalImage image_of(const Basis& basis, const std::vector<double>& c, int width, int height) {
  SphericalImage img = SphericalImage::equirect(width, height, 1);
  std::vector<double> v(basis.size());
  img.fill([&](const Vec3& d, float* out) {
    basis.eval(std::span<const Vec3>(&d, 1), v.data(), 1);
    double s = 0;
    for (size_t i = 0; i < v.size(); ++i) s += c[i] * v[i];
    out[0] = static_cast<float>(s);
  });
  return img;
}

TEST_CASE("a band-limited SH function is reproduced, at 8 and 24 bands", "[poly]") {
  for (int bands : {8, 24}) {
    const auto basis = make_sh_basis(bands);
    const auto c = random_coefficients(basis->size(), 11 + bands);
    // Exact quadrature: projection returns the coefficients to rounding.
    const SphereQuadrature q = product_quadrature(bands + 2, 2 * bands + 2, Domain::kSphere);
    const Eigen::MatrixXd v = test::basis_values(*basis, q.directions);
    Eigen::VectorXd f = v.transpose() * Eigen::Map<const Eigen::VectorXd>(c.data(), c.size());
    Eigen::VectorXd proj = v * (Eigen::Map<const Eigen::VectorXd>(q.weights.data(), q.weights.size()).array() *
                                f.array()).matrix();
    const double exact_dev = (proj - Eigen::Map<const Eigen::VectorXd>(c.data(), c.size())).cwiseAbs().maxCoeff();
    INFO("bands " << bands << " exact-quadrature coefficient error " << exact_dev);
    CHECK(exact_dev < 1e-11);

    // Through the model on an equirect image (float texels): least squares recovers the
    // function to float precision; projection to the pixel grid's quadrature error.
    const SphericalImage img = image_of(*basis, c, 8 * bands, 4 * bands);
    const Target target(img, Domain::kSphere);
    for (const char* fit : {"lsq", "project"}) {
      auto m = create("sh:bands=" + std::to_string(bands) + ",fit=" + fit);
      FitSummary summary;
      REQUIRE(m->fit(target, {}, &summary).ok());
      CHECK_FALSE(summary.method.empty());
      double dev = 0;
      for (size_t i = 0; i < c.size(); ++i) dev = std::max(dev, std::abs(poly(*m).coefficients()[i] - c[i]));
      INFO("bands " << bands << " fit " << fit << ": max coefficient error " << dev << " (" << summary.method << ")");
      CHECK(dev < (std::string(fit) == "lsq" ? 1e-4 : 2e-2));
    }
  }
}

TEST_CASE("white furnace: a constant map gives only the DC coefficient", "[poly]") {
  SphericalImage img = SphericalImage::equirect(256, 128, 1);
  img.fill([](const Vec3&, float* out) { out[0] = 2.5f; });
  const Target target(img, Domain::kSphere);
  for (const char* fit : {"project", "lsq"}) {
    auto m = create(std::string("sh:bands=8,fit=") + fit);
    REQUIRE(m->fit(target, {}, nullptr).ok());
    const auto& c = poly(*m).coefficients();
    CHECK(c[0] == Approx(2.5 * std::sqrt(kFourPi)).epsilon(1e-6));
    double rest = 0;
    for (size_t i = 1; i < c.size(); ++i) rest = std::max(rest, std::abs(static_cast<double>(c[i])));
    INFO(fit << ": largest non-DC coefficient " << rest);
    // Projection leaks O(h^2) into the zonal bands through the midpoint rule in theta.
    CHECK(rest < (std::string(fit) == "lsq" ? 1e-5 : 1e-3));
  }
}

TEST_CASE("SH band energy is invariant under rotation", "[poly]") {
  const int bands = 10;
  const auto basis = make_sh_basis(bands);
  const auto c = random_coefficients(basis->size(), 5);
  const SphereQuadrature q = product_quadrature(bands + 2, 2 * bands + 2, Domain::kSphere);
  // A rotation about a tilted axis by 1.1 rad (Rodrigues).
  const Vec3 axis = normalize(Vec3{0.3, -0.8, 0.5});
  const double angle = 1.1, ca = std::cos(angle), sa = std::sin(angle);
  auto rotate = [&](const Vec3& v) { return v * ca + cross(axis, v) * sa + axis * (dot(axis, v) * (1 - ca)); };
  std::vector<Vec3> rotated(q.directions.size());
  for (size_t k = 0; k < rotated.size(); ++k) rotated[k] = rotate(q.directions[k]);
  const Eigen::Map<const Eigen::VectorXd> cv(c.data(), c.size());
  const Eigen::VectorXd f = test::basis_values(*basis, rotated).transpose() * cv;  // f(R d)
  const Eigen::MatrixXd v = test::basis_values(*basis, q.directions);
  const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(q.weights.data(), q.weights.size());
  const Eigen::VectorXd proj = v * (w.array() * f.array()).matrix();
  for (int l = 0; l < bands; ++l) {
    double e0 = 0, e1 = 0;
    for (int m = -l; m <= l; ++m) e0 += cv[sh_index(l, m)] * cv[sh_index(l, m)], e1 += proj[sh_index(l, m)] * proj[sh_index(l, m)];
    INFO("band " << l);
    CHECK(e1 == Approx(e0).epsilon(1e-10));
  }
  // Not trivially: the rotation does change the coefficients.
  CHECK((proj - cv).cwiseAbs().maxCoeff() > 0.1);
}

TEST_CASE("100 bands: fitting and evaluation stay finite", "[poly]") {
  SphericalImage img = SphericalImage::equirect(200, 100, 1);
  img.fill([](const Vec3& d, float* out) { out[0] = d.z > 0.9 ? 10.0f : 0.1f; });
  const Target target(img, Domain::kSphere);
  auto m = create("sh:bands=100");
  REQUIRE(m->fit(target, {0, 0, {}}, nullptr).ok());
  for (float c : poly(*m).coefficients()) REQUIRE(std::isfinite(c));
  for (const Vec3& d : {Vec3{0, 0, 1}, Vec3{0, 0, -1}, Vec3{1e-12, 0, 1}, Vec3{1, 0, 0}}) {
    float v;
    m->eval(normalize(d), &v);
    CHECK(std::isfinite(v));
  }
}

TEST_CASE("Lanczos window scales band l by Eq. 10 and reduces ringing", "[poly]") {
  // A small bright cap: the classic ringing case.
  SphericalImage img = SphericalImage::equirect(256, 128, 1);
  img.fill([](const Vec3& d, float* out) { out[0] = d.z > 0.95 ? 1.0f : 0.0f; });
  const Target target(img, Domain::kSphere);
  auto plain = create("sh:bands=8");
  auto windowed = create("sh:bands=8,window=lanczos");
  REQUIRE(plain->fit(target, {}, nullptr).ok());
  REQUIRE(windowed->fit(target, {}, nullptr).ok());
  for (int l = 0; l < 8; ++l) {
    for (int m = -l; m <= l; ++m) {
      const size_t i = sh_index(l, m);
      CHECK(poly(*windowed).coefficients()[i] ==
            Approx(poly(*plain).coefficients()[i] * lanczos_window(l, 8)).margin(1e-7));
    }
  }
  auto min_value = [&](const Model& m) {
    float lo = 1e30f, v;
    for (size_t s = 0; s < target.size(); ++s) {
      m.eval(target.direction(s), &v);
      lo = std::min(lo, v);
    }
    return lo;
  };
  const float ring_plain = min_value(*plain), ring_windowed = min_value(*windowed);
  INFO("most negative value: plain " << ring_plain << ", lanczos " << ring_windowed);
  CHECK(ring_plain < -0.005f);
  CHECK(ring_windowed > ring_plain * 0.5f);
  CHECK(windowed->spec() == "sh:bands=8,window=lanczos,fit=project");
}

TEST_CASE("negative texels and 1e6 HDR peaks", "[poly]") {
  SphericalImage img = SphericalImage::equirect(128, 64, 3);
  img.fill([](const Vec3& d, float* out) {
    out[0] = static_cast<float>(d.x - 0.2);  // negative over half the sphere
    out[1] = 0.5f;
    out[2] = -1.0f;
  });
  img.pixel(img.index(0, 40, 20))[1] = 1e6f;
  img.pixel(img.index(0, 90, 45))[0] = -3e5f;
  const Target target(img, Domain::kSphere);
  long double dc[3] = {0, 0, 0};
  for (size_t s = 0; s < target.size(); ++s) {
    for (int ch = 0; ch < 3; ++ch) dc[ch] += static_cast<long double>(target.solid_angle(s)) * target.value(s)[ch];
  }
  for (Precision p : {Precision::kF32, Precision::kF16}) {
    auto m = create("sh:bands=12", Domain::kSphere, 3, 0, p);
    REQUIRE(m->fit(target, {}, nullptr).ok());
    const auto& c = poly(*m).coefficients();
    for (float v : c) REQUIRE(std::isfinite(v));
    const double tol = p == Precision::kF32 ? 1e-6 : 1e-3;
    for (int ch = 0; ch < 3; ++ch) {
      CHECK(c[ch] == Approx(static_cast<double>(dc[ch]) / std::sqrt(kFourPi)).epsilon(tol).margin(1e-6));
    }
  }
  // Beyond the f16 range the coefficients are clamped to it, never infinite.
  img.pixel(img.index(0, 40, 20))[1] = 1e12f;
  const Target huge(img, Domain::kSphere);
  auto m = create("sh:bands=4", Domain::kSphere, 3, 0, Precision::kF16);
  REQUIRE(m->fit(huge, {}, nullptr).ok());
  for (float v : poly(*m).coefficients()) CHECK(std::abs(v) <= 65504.0f);
}

TEST_CASE("every poly family: encode -> decode round trip, bit-exact evaluation", "[poly]") {
  SphericalImage img = SphericalImage::equirect(96, 48, 3);
  img.fill([](const Vec3& d, float* out) {
    out[0] = static_cast<float>(1 + d.x * d.z);
    out[1] = static_cast<float>(std::exp(4 * (d.z - 1)));
    out[2] = static_cast<float>(0.3 - d.y);
  });
  const char* specs[] = {"sh:bands=5",          "sh:bands=4,hemi=odd",    "sh:bands=4,hemi=even", "sh:bands=4,hemi=lsq",
                         "hsh:bands=5",         "hbasis:bands=4",         "zernike:bands=6",      "makhotkin:bands=4",
                         "makhotkin:bands=4,ortho=1,window=lanczos"};
  for (const char* spec : specs) {
    const Domain domain = std::string(spec).find("sh:bands=5") == 0 ? Domain::kSphere : Domain::kHemisphere;
    for (Precision p : {Precision::kF32, Precision::kF16}) {
      auto m = create(spec, domain, 3, 0, p);
      const Target target(img, domain);
      FitSummary summary;
      REQUIRE(m->fit(target, {}, &summary).ok());
      const auto blob = encode_blob(*m);
      CHECK(blob.size() == model_blob_size(*m));
      auto back = decode_blob(blob);
      INFO(spec << ": " << back.status().message());
      REQUIRE(back.ok());
      CHECK(back->model->spec() == m->spec());
      CHECK(encode_blob(*back->model) == blob);
      for (const Vec3& d : {Vec3{0, 0, 1}, normalize(Vec3{1, 2, 0.5}), normalize(Vec3{-1, 0.1, 0.01})}) {
        float a[3], b[3];
        m->eval(d, a);
        back->model->eval(d, b);
        for (int ch = 0; ch < 3; ++ch) CHECK(a[ch] == b[ch]);
      }
      // Every truncated prefix is rejected.
      for (size_t n = 0; n < blob.size(); n += std::max<size_t>(1, blob.size() / 23)) {
        CHECK_FALSE(decode_blob(std::span<const uint8_t>(blob.data(), n)).ok());
      }
      const auto j = m->describe();
      CHECK(j.contains("fit_method"));
    }
  }
}

TEST_CASE("fit method is reported and matches the basis", "[poly]") {
  SphericalImage img = SphericalImage::equirect(64, 32, 1);
  img.fill([](const Vec3& d, float* out) { out[0] = static_cast<float>(d.z); });
  const Target target(img, Domain::kHemisphere);
  FitSummary s1, s2;
  auto z = create("zernike:bands=4", Domain::kHemisphere);
  REQUIRE(z->fit(target, {}, &s1).ok());
  CHECK(s1.method.find("projection") == 0);
  auto h = create("hbasis:bands=4", Domain::kHemisphere);
  REQUIRE(h->fit(target, {}, &s2).ok());
  CHECK(s2.method.find("least squares") == 0);
  CHECK(h->spec() == "hbasis:bands=4,window=none,fit=lsq");
  CHECK(z->describe()["fit_method"].get<std::string>() == s1.method);
}

TEST_CASE("domains, keys and bad specs give clear errors", "[poly]") {
  ModelContext sphere;
  sphere.channels = 1;
  for (const char* name : {"hsh", "hbasis", "zernike", "makhotkin"}) {
    auto r = Registry::instance().create(std::string(name) + ":bands=3", sphere);
    REQUIRE_FALSE(r.ok());
    CHECK(r.status().code() == ErrorCode::kUnsupported);
    CHECK(r.status().message().find("sphere") != std::string::npos);
  }
  auto bad = [&](const std::string& spec, Domain domain) {
    ModelContext c = sphere;
    c.domain = domain;
    auto r = Registry::instance().create(spec, c);
    INFO(spec);
    CHECK_FALSE(r.ok());
    return r.ok() ? std::string() : r.status().message();
  };
  CHECK(bad("sh:bands=3,hemi=odd", Domain::kSphere).find("hemisphere") != std::string::npos);
  CHECK(bad("hbasis:bands=3,fit=project", Domain::kHemisphere).find("orthonormal") != std::string::npos);
  CHECK(bad("makhotkin:bands=3,fit=project", Domain::kHemisphere).find("orthonormal") != std::string::npos);
  bad("sh:bands=0", Domain::kSphere);
  bad("sh:bands=3,window=hann", Domain::kSphere);
  bad("sh:bands=3,colour=1", Domain::kSphere);
  bad("sh", Domain::kSphere);  // neither budget nor bands
  CHECK(create("makhotkin:bands=3,ortho=1", Domain::kHemisphere)->spec() ==
        "makhotkin:bands=3,ortho=1,window=none,fit=project");
  CHECK(create("sh:bands=3", Domain::kHemisphere)->spec().find(",hemi=") != std::string::npos);
}

TEST_CASE("bands from the budget: the largest that fits", "[poly]") {
  for (const char* name : {"sh", "hsh", "zernike", "makhotkin", "hbasis"}) {
    const Domain domain = std::string(name) == "sh" ? Domain::kSphere : Domain::kHemisphere;
    for (Precision p : {Precision::kF32, Precision::kF16}) {
      const size_t budget = 700;
      auto m = create(name, domain, 3, budget, p);
      const size_t bytes = model_blob_size(*m);
      CHECK(bytes <= budget);
      const int bands = poly(*m).settings().bands;
      auto bigger = create(std::string(name) + ":bands=" + std::to_string(bands + 1), domain, 3, 0, p);
      INFO(name << " bands " << bands << " bytes " << bytes);
      CHECK(model_blob_size(*bigger) > budget);
    }
  }
}

TEST_CASE("hostile poly configs are rejected", "[poly]") {
  SphericalImage img = SphericalImage::equirect(32, 16, 1);
  const Target target(img, Domain::kSphere);
  auto m = create("sh:bands=3");
  REQUIRE(m->fit(target, {}, nullptr).ok());
  const auto blob = encode_blob(*m);
  auto frame = format::read_blob(blob);
  REQUIRE(frame.ok());
  auto with_config = [&](std::vector<uint8_t> config) {
    format::Blob b = frame.value();
    b.config = std::move(config);
    return decode_blob(format::write_blob(b));
  };
  CHECK(with_config({0x80, 0x80, 0x80, 0x80, 0x10, 0, 0}).status().code() == ErrorCode::kCorruptBlob);  // 2^32 bands
  CHECK(with_config({3, 0x04, 0}).status().message().find("reserved") != std::string::npos);
  CHECK_FALSE(with_config({3, 0, 2}).ok());  // hemisphere variant in a sphere blob
  CHECK_FALSE(with_config({3, 0}).ok());     // truncated config
  CHECK(with_config({3, 0, 0}).ok());
}

TEST_CASE("projection and least squares are identical for 1 and 2 threads", "[poly]") {
  SphericalImage img = SphericalImage::equirect(400, 200, 3);
  img.fill([](const Vec3& d, float* out) {
    out[0] = static_cast<float>(std::sin(5 * d.x) + d.z);
    out[1] = static_cast<float>(d.y * d.y);
    out[2] = 1.0f;
  });
  for (const char* spec : {"sh:bands=6", "sh:bands=6,fit=lsq"}) {
    const Target target(img, Domain::kSphere);
    auto a = create(spec, Domain::kSphere, 3), b = create(spec, Domain::kSphere, 3);
    REQUIRE(a->fit(target, {1, 0, {}}, nullptr).ok());
    REQUIRE(b->fit(target, {2, 0, {}}, nullptr).ok());
    CHECK(encode_blob(*a) == encode_blob(*b));
  }
}

}  // namespace
}  // namespace sphc
