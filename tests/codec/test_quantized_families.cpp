// Every family with a quantized form (precision q), on the bundled sample map: the blob fits
// the budget and uses it, decodes bit-exactly to the encoder's model, is deterministic, and
// reaches the float32 form's error in at most half the bytes (issue 8's criterion).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "sample_maps.h"
#include "codec/codec.h"
#include "codec/encode.h"
#include "core/point_sets.h"
#include "format/blob.h"
#include "image/io.h"
#include "model/registry.h"

namespace sphc {
namespace {

const SphericalImage& apartment() { return testing::apartment_sample(); }

EncodeResult encode(const std::string& spec, size_t budget, Precision precision, Domain domain = Domain::kSphere) {
  EncodeOptions o;
  o.spec = spec;
  o.context.budget = budget;
  o.context.precision = precision;
  o.context.domain = domain;
  o.fit.threads = 2;
  auto r = encode_image(apartment(), o);
  INFO(spec << " at " << budget << " bytes, " << to_string(precision) << ": " << (r.ok() ? "" : r.status().message()));
  REQUIRE(r.ok());
  return std::move(r.value());
}

}  // namespace

TEST_CASE("quantized families: budget used, bit-exact round trip, deterministic", "[quantized]") {
  const std::vector<std::pair<std::string, Domain>> specs = {
      {"sh", Domain::kSphere},          {"sh", Domain::kHemisphere}, {"hsh", Domain::kHemisphere},
      {"zernike", Domain::kHemisphere}, {"wavelet2d:map=polar", Domain::kSphere},
      {"cube", Domain::kSphere},        {"icosa", Domain::kSphere},  {"hemi", Domain::kHemisphere},
      {"polar:fit=lsq", Domain::kSphere}};
  for (const auto& [spec, domain] : specs) {
    for (size_t budget : {300, 1500}) {
      INFO(spec << " " << to_string(domain) << " budget " << budget);
      const EncodeResult r = encode(spec, budget, Precision::kQuantized, domain);
      CHECK(r.blob.size() <= budget);
      CHECK(r.blob.size() > budget * 8 / 10);
      auto decoded = decode_blob(r.blob);
      REQUIRE(decoded.ok());
      CHECK(encode_blob(*decoded->model) == r.blob);
      for (const Vec3& d : golden_ratio_points(200)) {
        const Vec3 v = domain == Domain::kHemisphere ? Vec3(d.x, d.y, std::abs(d.z)) : d;
        float a[3], b[3];
        r.model->eval(v, a);
        decoded->model->eval(v, b);
        for (int c = 0; c < 3; ++c) REQUIRE(a[c] == b[c]);
      }
      CHECK(encode(spec, budget, Precision::kQuantized, domain).blob == r.blob);
    }
  }
}

TEST_CASE("quantized families reach the float32 error in at most half the bytes", "[quantized]") {
  for (const std::string spec : {"sh", "wavelet2d:map=cube", "cube", "healpix"}) {
    for (size_t budget : {1024, 4096}) {
      const double f32 = encode(spec, budget, Precision::kF32).metrics.rmse;
      const double q = encode(spec, budget / 2, Precision::kQuantized).metrics.rmse;
      INFO(spec << ": f32 at " << budget << " bytes rmse " << f32 << ", q at " << budget / 2 << " bytes rmse " << q);
      CHECK(q < f32);
    }
  }
}

TEST_CASE("quantized sh: hostile payloads decode to finite coefficients or are refused", "[quantized]") {
  const EncodeResult r = encode("sh", 400, Precision::kQuantized);
  auto good = decode_blob(r.blob);
  REQUIRE(good.ok());
  format::ByteWriter config;
  good->model->write_config(config);
  std::mt19937 rng(17);
  for (int trial = 0; trial < 60; ++trial) {
    format::Blob blob;
    blob.header.format_version = 2;
    blob.header.kind = ModelKind::kSphericalHarmonics;
    blob.header.precision = Precision::kQuantized;
    blob.header.channels = 3;
    blob.config = config.bytes();
    blob.payload.resize(static_cast<size_t>(rng() % 100));
    for (auto& b : blob.payload) b = static_cast<uint8_t>(rng());
    auto decoded = decode_blob(format::write_blob(blob));
    if (!decoded.ok()) {
      CHECK_FALSE(decoded.status().message().empty());
      continue;
    }
    for (const Vec3& d : golden_ratio_points(20)) {
      float v[3];
      decoded->model->eval(d, v);
      for (float x : v) REQUIRE(std::isfinite(x));
    }
  }
}

TEST_CASE("quantized grids: a config claiming more values than the payload justifies is refused", "[quantized]") {
  ModelContext context;
  context.precision = Precision::kQuantized;
  auto big = Registry::instance().create("cube:size=4096", context);  // 6 * 4096^2 * 3 values
  REQUIRE(big.ok());
  format::Blob blob;
  blob.header.format_version = 2;
  blob.header.kind = ModelKind::kCube;
  blob.header.precision = Precision::kQuantized;
  blob.header.channels = 3;
  format::ByteWriter config;
  big.value()->write_config(config);
  blob.config = config.bytes();
  blob.payload = {0, 0x80, 1, 2, 3, 4, 5, 6, 7, 8};
  auto decoded = decode_blob(format::write_blob(blob));
  REQUIRE_FALSE(decoded.ok());
  CHECK(decoded.status().message().find("values per byte") != std::string::npos);
}

TEST_CASE("quantized sh: a constant map is reproduced (white furnace)", "[quantized]") {
  SphericalImage image = SphericalImage::equirect(64, 32, 3);
  image.fill([](const Vec3&, float* out) { out[0] = 2.0f, out[1] = 1.0f, out[2] = 0.5f; });
  EncodeOptions o;
  o.spec = "sh:bands=4";  // few bands: the 64 x 32 quadrature is near exact for them
  o.context.budget = 200;
  o.context.precision = Precision::kQuantized;
  auto r = encode_image(image, o);
  REQUIRE(r.ok());
  o.context.precision = Precision::kF32;
  o.context.budget = 0;  // 4 bands in f32 need 208 bytes
  auto f32 = encode_image(image, o);
  REQUIRE(f32.ok());
  // The quadrature's own error, not the quantizer's: q matches f32 and stays under 0.1 %.
  CHECK(r->metrics.rmse <= f32->metrics.rmse * 1.01 + 1e-6);
  CHECK(r->metrics.rmse < 2e-3 * 2.0);
}

}  // namespace sphc
