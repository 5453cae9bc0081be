// wavelet2d's quantized, range-coded payload (precision q): the subband coder, budgets, blob
// round trips, determinism, hostile streams and the rate it saves over f16.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "codec/codec.h"
#include "core/point_sets.h"
#include "format/blob.h"
#include "format/quantizer.h"
#include "metrics/metrics.h"
#include "wavelet/lifting.h"
#include "wavelet/subband_coder.h"
#include "wavelet_test_util.h"

namespace sphc {
using namespace wavelet_test;

namespace {
SphericalImage sky_with_sun() {
  const Vec3 sun = normalize(Vec3(0.4, -0.2, 0.6));
  return synthetic_equirect(256, 3, [&](const Vec3& d, float* out) {
    const double lobe = std::exp(300 * (dot(d, sun) - 1)) * 2000;
    for (int c = 0; c < 3; ++c) {
      out[c] = static_cast<float>(lobe + 0.5 + 0.3 * d.z * (c + 1) + 0.1 * std::sin(9 * d.x) * std::cos(5 * d.y));
    }
  });
}

double rmse_on(const Model& model, const Target& target) {
  double sum = 0;
  for (size_t s = 0; s < target.size(); ++s) {
    float v[4];
    model.eval(target.direction(s), v);
    for (int c = 0; c < target.channels(); ++c) {
      const double e = v[c] - target.value(s)[c];
      sum += e * e;
    }
  }
  return std::sqrt(sum / (target.size() * target.channels()));
}
}  // namespace

TEST_CASE("quantizer step codes are exact, monotone and invertible", "[wavelet][quantized]") {
  CHECK(format::step_from_code(0) == std::ldexp(1.0, -128));
  CHECK(format::step_from_code(128 << 8) == 1.0);
  for (uint32_t code = 1; code < 65536; code += 97) {
    CHECK(format::step_from_code(static_cast<uint16_t>(code)) > format::step_from_code(static_cast<uint16_t>(code - 1)));
    CHECK(format::code_at_most(format::step_from_code(static_cast<uint16_t>(code))) == code);
  }
  CHECK(format::quantize(0.39, 1.0) == 0);  // dead zone
  CHECK(format::quantize(0.61, 1.0) == 1);
  CHECK(format::quantize(-2.7, 1.0) == -3);
  CHECK(format::quantize(1e300, 1e-300) == format::kMaxQuantized);
}

TEST_CASE("subband coder round-trips sparse and dense planes of every size", "[wavelet][quantized]") {
  std::mt19937 rng(5);
  const std::vector<uint8_t> classes = {0, 1, 1};
  for (int n : {1, 2, 8, 64}) {
    const int levels = std::countr_zero(static_cast<unsigned>(n));
    for (double density : {0.0, 0.01, 0.3, 1.0}) {
      std::vector<int32_t> q(static_cast<size_t>(3) * n * n, 0);
      std::geometric_distribution<int> magnitude(0.3);
      for (auto& v : q) {
        if (std::uniform_real_distribution<double>(0, 1)(rng) < density) v = (rng() & 1 ? 1 : -1) * (1 + magnitude(rng));
      }
      q[0] = 1 << 20;  // a large DC value
      for (SubbandContexts contexts : {SubbandContexts::kParent, SubbandContexts::kNeighbourhood}) {
        const SubbandLayout layout{3, n, levels, contexts};
        const auto bytes = encode_subbands(layout, q, classes);
        INFO("n " << n << " density " << density << " contexts " << static_cast<int>(contexts));
        CHECK(decode_subbands(layout, bytes, classes, format::kMaxQuantized) == q);
        if (density == 0.0) CHECK(bytes.size() < 12);  // empty planes cost almost nothing
      }
    }
  }
}

TEST_CASE("subband coder: garbage streams decode to bounded values without crashing", "[wavelet][quantized]") {
  std::mt19937 rng(9);
  const std::vector<uint8_t> classes = {0, 1};
  for (int trial = 0; trial < 100; ++trial) {
    const SubbandLayout layout{2, 32, 5, trial % 2 ? SubbandContexts::kParent : SubbandContexts::kNeighbourhood};
    std::vector<uint8_t> junk(static_cast<size_t>(rng() % 300));
    for (auto& b : junk) b = static_cast<uint8_t>(rng());
    const auto q = decode_subbands(layout, junk, classes, 1000);
    REQUIRE(q.size() == 2u * 32 * 32);
    for (int32_t v : q) REQUIRE(std::abs(v) <= 1000);
  }
}

TEST_CASE("wavelet2d q: within budget, uses it, round-trips bit-exactly and deterministically", "[wavelet][quantized]") {
  const SphericalImage image = sky_with_sun();
  const Target target(image, Domain::kSphere);
  for (const char* spec : {"wavelet2d:map=octa,basis=cdf97", "wavelet2d:map=cube,basis=cdf53", "wavelet2d:map=healpix,basis=haar"}) {
    double previous = 1e300;
    for (size_t budget : {200, 1000, 4000, 16000}) {
      INFO(spec << " budget " << budget);
      auto model = fit_model(spec, target, budget, Precision::kQuantized);
      const auto blob = encode_blob(*model);
      CHECK(blob.size() <= budget);
      CHECK(blob.size() > budget * 9 / 10);
      CHECK(blob[4] == 2);  // quantized blobs need format version 2
      auto decoded = decode_blob(blob);
      REQUIRE(decoded.ok());
      CHECK(encode_blob(*decoded->model) == blob);
      for (const Vec3& d : golden_ratio_points(300)) {
        float a[3], b[3];
        model->eval(d, a);
        decoded->model->eval(d, b);
        for (int c = 0; c < 3; ++c) REQUIRE(a[c] == b[c]);
      }
      CHECK(encode_blob(*fit_model(spec, target, budget, Precision::kQuantized)) == blob);
      const double e = rmse_on(*model, target);
      CHECK(e <= previous * (1 + 1e-4));  // lower, or at the grid's own resampling floor
      previous = e;
    }
  }
}

TEST_CASE("wavelet2d q reaches the f16 error in at most half the bytes", "[wavelet][quantized]") {
  const SphericalImage image = sky_with_sun();
  const Target target(image, Domain::kSphere);
  for (size_t budget : {1000, 4000}) {
    const double f16 = rmse_on(*fit_model("wavelet2d:map=octa,basis=cdf97", target, budget, Precision::kF16), target);
    const double q = rmse_on(*fit_model("wavelet2d:map=octa,basis=cdf97", target, budget / 2, Precision::kQuantized), target);
    INFO("budget " << budget << ": f16 " << f16 << ", q at half the bytes " << q);
    CHECK(q < f16);
  }
}

TEST_CASE("wavelet2d q: zero, constant and NaN-free HDR inputs", "[wavelet][quantized]") {
  for (float level : {0.0f, 3.5f, 60000.0f}) {
    const SphericalImage image = synthetic_equirect(64, 3, [&](const Vec3&, float* out) { out[0] = out[1] = out[2] = level; });
    const Target target(image, Domain::kSphere);
    auto model = fit_model("wavelet2d:map=octa,basis=cdf97", target, 300, Precision::kQuantized);
    for (const Vec3& d : golden_ratio_points(100)) {
      float v[3];
      model->eval(d, v);
      for (float x : v) REQUIRE(std::abs(x - level) <= 1e-3f * (1 + level));
    }
  }
}

TEST_CASE("wavelet2d q: hostile payloads are refused or decode to finite values", "[wavelet][quantized]") {
  const SphericalImage image = sky_with_sun();
  const Target target(image, Domain::kSphere);
  auto model = fit_model("wavelet2d:map=octa,basis=cdf97", target, 600, Precision::kQuantized);
  format::ByteWriter config;
  model->write_config(config);
  std::mt19937 rng(13);
  for (int trial = 0; trial < 40; ++trial) {
    format::Blob blob;
    blob.header.format_version = 2;
    blob.header.kind = ModelKind::kWavelet2d;
    blob.header.precision = Precision::kQuantized;
    blob.header.channels = 3;
    blob.config = config.bytes();
    blob.payload.resize(static_cast<size_t>(rng() % 200));
    for (auto& b : blob.payload) b = static_cast<uint8_t>(rng());
    if (blob.payload.size() >= 2) blob.payload[1] = static_cast<uint8_t>(rng() % 256);  // any step, up to 2^128
    auto decoded = decode_blob(format::write_blob(blob));
    if (!decoded.ok()) continue;
    for (const Vec3& d : golden_ratio_points(50)) {
      float v[3];
      decoded->model->eval(d, v);
      for (float x : v) REQUIRE(std::isfinite(x));
    }
  }
  // A version-1 blob may not claim quantized storage.
  format::Blob old;
  old.header.format_version = 1;
  old.header.kind = ModelKind::kWavelet2d;
  old.header.precision = Precision::kQuantized;
  old.config = config.bytes();
  auto refused = decode_blob(format::write_blob(old));
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.status().message().find("format version 2") != std::string::npos);
}

TEST_CASE("families without a quantized form refuse precision q by name", "[wavelet][quantized]") {
  ModelContext context;
  context.precision = Precision::kQuantized;
  context.budget = 4096;
  for (const ModelFamily& family : Registry::instance().families()) {
    if (family.domains.front() != Domain::kSphere) continue;
    auto model = Registry::instance().create(family.name, context);
    INFO(family.name << ": " << (model.ok() ? "accepted" : model.status().message()));
    if (family.quantized) {
      CHECK(model.ok());
    } else {
      REQUIRE_FALSE(model.ok());
      CHECK(model.status().message().find("no quantized form") != std::string::npos);
    }
  }
}

}  // namespace sphc
