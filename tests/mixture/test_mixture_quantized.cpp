// Quantized srbf and mix (precision q): the octahedral centre code, budgets, bit-exact round
// trips, determinism, hostile payloads, and the issue-8 criterion (q reaches the float32
// error of the same family in at most half the bytes) on the bundled sample and, where it
// exists, on ../shared/data.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "codec/codec.h"
#include "codec/encode.h"
#include "eval/auto_select.h"
#include "core/point_sets.h"
#include "format/blob.h"
#include "mixture/mixture_model.h"
#include "mixture/quantized_payload.h"
#include "mixture_test_util.h"
#include "model/registry.h"

using namespace sphc;
using namespace sphc::mixture;

namespace {

// The bundled apartment map, area-averaged to a size the fits handle in a fraction of a second.
const SphericalImage& apartment(int width) {
  static std::map<int, SphericalImage> cache;
  auto it = cache.find(width);
  if (it == cache.end()) {
    auto loaded = testing::load_small(std::string(SPHC_SOURCE_DIR) + "/samples/equirect-pmndrs-apartment/apartment.exr",
                                      width, width / 2);
    REQUIRE(loaded.has_value());
    it = cache.emplace(width, std::move(*loaded)).first;
  }
  return it->second;
}

EncodeResult encode(const SphericalImage& image, const std::string& spec, size_t budget, Precision precision,
                    Domain domain = Domain::kSphere) {
  EncodeOptions o;
  o.spec = spec;
  o.context.budget = budget;
  o.context.precision = precision;
  o.context.domain = domain;
  o.fit.threads = 2;
  auto r = encode_image(image, o);
  INFO(spec << " at " << budget << " bytes, " << to_string(precision) << ": " << (r.ok() ? "" : r.status().message()));
  REQUIRE(r.ok());
  return std::move(r.value());
}

double angle(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(dot(a, b), -1.0, 1.0)); }

format::Blob quantized_blob(ModelKind kind, Domain domain, const std::vector<uint8_t>& config, std::vector<uint8_t> payload) {
  format::Blob blob;
  blob.header.format_version = 2;
  blob.header.kind = kind;
  blob.header.precision = Precision::kQuantized;
  blob.header.channels = 3;
  blob.header.domain = domain;
  blob.config = config;
  blob.payload = std::move(payload);
  return blob;
}

}  // namespace

TEST_CASE("octahedral centre codes: every code decodes to a unit vector and the error falls with the bits", "[mixture][quantized]") {
  for (Domain domain : {Domain::kSphere, Domain::kHemisphere}) {
    for (int bits : {6, 10, 14}) {
      double worst = 0;
      for (const Vec3& p : golden_ratio_points(4000, domain)) {
        const uint32_t code = encode_direction(p, bits, domain);
        REQUIRE(code < direction_levels(bits) * direction_levels(bits));
        const Vec3 back = decode_direction(code, bits, domain);
        REQUIRE(std::abs(length(back) - 1) < 1e-12);
        worst = std::max(worst, angle(p, back));
      }
      // The octahedral cell is about 2 / (2^(bits-1) - 1) wide on the square, which the map
      // stretches by at most a factor ~2.5 in angle (sphere; the hemisphere's unfolding
      // doubles the square's coverage of each half, so its cells are finer).
      INFO(to_string(domain) << " bits " << bits << " worst " << worst);
      CHECK(worst < 2.5 / ((1 << (bits - 1)) - 1));
      CHECK(worst > 0.05 / ((1 << (bits - 1)) - 1));  // not a degenerate code
    }
  }
  // Exact axes survive (signed normalization has 0 and +-1).
  for (const Vec3& axis : {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1)}) {
    CHECK(angle(decode_direction(encode_direction(axis, 8, Domain::kSphere), 8, Domain::kSphere), axis) < 1e-12);
  }
}

TEST_CASE("quantized srbf and mix: within the budget, bit-exact round trip, deterministic", "[mixture][quantized]") {
  const SphericalImage& image = apartment(64);
  const std::vector<std::pair<std::string, Domain>> specs = {
      {"srbf", Domain::kSphere},
      {"srbf:centers=hammersley,kernel=cos", Domain::kHemisphere},
      {"mix", Domain::kSphere},
      {"mix:kernel=cos-aniso,fit=em", Domain::kSphere},
      {"mix:kernel=vmf", Domain::kHemisphere},
  };
  for (const auto& [spec, domain] : specs) {
    for (size_t budget : {300, 700}) {
      INFO(spec << " " << to_string(domain) << " budget " << budget);
      const EncodeResult r = encode(image, spec, budget, Precision::kQuantized, domain);
      CHECK(r.blob.size() <= budget);
      CHECK(r.blob.size() > budget * 8 / 10);
      auto decoded = decode_blob(r.blob);
      REQUIRE(decoded.ok());
      CHECK(decoded->model->spec() == r.spec);
      CHECK(encode_blob(*decoded->model) == r.blob);
      for (const Vec3& d : golden_ratio_points(300)) {
        const Vec3 v = domain == Domain::kHemisphere ? Vec3(d.x, d.y, std::abs(d.z)) : d;
        float a[3], b[3];
        r.model->eval(v, a);
        decoded->model->eval(v, b);
        for (int c = 0; c < 3; ++c) REQUIRE(a[c] == b[c]);
      }
      CHECK(encode(image, spec, budget, Precision::kQuantized, domain).blob == r.blob);
    }
  }
}

TEST_CASE("quantized mixtures keep an explicit lobe count and refuse a budget that cannot hold it", "[mixture][quantized]") {
  const SphericalImage& image = apartment(64);
  const EncodeResult r = encode(image, "mix:lobes=12", 400, Precision::kQuantized);
  CHECK(r.spec.find("lobes=12,") != std::string::npos);
  const EncodeResult s = encode(image, "srbf:lobes=50", 400, Precision::kQuantized);
  CHECK(s.spec.find("lobes=50,") != std::string::npos);
  EncodeOptions o;
  o.spec = "mix:lobes=200";
  o.context.budget = 200;
  o.context.precision = Precision::kQuantized;
  auto too_small = encode_image(image, o);
  REQUIRE_FALSE(too_small.ok());
  CHECK_FALSE(too_small.status().message().empty());
}

TEST_CASE("quantized srbf reproduces a constant map through its offset", "[mixture][quantized]") {
  SphericalImage image = SphericalImage::equirect(64, 32, 3);
  image.fill([](const Vec3&, float* out) { out[0] = 2.0f, out[1] = 1.0f, out[2] = 0.5f; });
  for (const char* spec : {"srbf", "mix:fit=lsq"}) {
    const EncodeResult r = encode(image, spec, 300, Precision::kQuantized);
    INFO(spec << " rmse " << r.metrics.rmse);
    CHECK(r.metrics.rmse < 1e-3);
  }
}

TEST_CASE("quantized mixtures: hostile payloads are refused with a message or decode to finite values", "[mixture][quantized]") {
  const SphericalImage& image = apartment(64);
  struct Case {
    std::string spec;
    ModelKind kind;
  };
  for (const Case& c : {Case{"srbf:lobes=40", ModelKind::kSrbf}, Case{"mix:lobes=10,fit=lsq", ModelKind::kMixture},
                        Case{"mix:lobes=6,kernel=kent,fit=lsq", ModelKind::kMixture}}) {
    const EncodeResult r = encode(image, c.spec, 0, Precision::kQuantized);
    auto good = decode_blob(r.blob);
    REQUIRE(good.ok());
    format::ByteWriter config;
    good->model->write_config(config);
    std::mt19937 rng(23);
    int refused = 0;
    for (int trial = 0; trial < 80; ++trial) {
      std::vector<uint8_t> payload(static_cast<size_t>(rng() % 120));
      for (auto& b : payload) b = static_cast<uint8_t>(rng());
      if (trial % 2 == 0 && payload.size() >= 4) payload[2] = static_cast<uint8_t>(2 + rng() % 14), payload[3] = rng() % 13;
      auto decoded = decode_blob(format::write_blob(quantized_blob(c.kind, Domain::kSphere, config.bytes(), payload)));
      if (!decoded.ok()) {
        ++refused;
        CHECK_FALSE(decoded.status().message().empty());
        continue;
      }
      for (const Vec3& d : golden_ratio_points(20)) {
        float v[3];
        decoded->model->eval(d, v);
        for (float x : v) REQUIRE(std::isfinite(x));
      }
    }
    INFO(c.spec << ": refused " << refused << " of 80");
    CHECK(refused > 0);
  }
}

TEST_CASE("quantized mixtures: counts and fields the payload cannot justify are refused", "[mixture][quantized]") {
  ModelContext context;
  context.precision = Precision::kQuantized;
  auto config_of = [&](const std::string& spec) {
    auto m = Registry::instance().create(spec, context);
    REQUIRE(m.ok());
    format::ByteWriter w;
    m.value()->write_config(w);
    return w.bytes();
  };
  auto refusal = [](const format::Blob& blob) {
    auto decoded = decode_blob(format::write_blob(blob));
    REQUIRE_FALSE(decoded.ok());
    return decoded.status().message();
  };
  // 2048 lobes in 10 bytes: refused before any centre is built.
  CHECK(refusal(quantized_blob(ModelKind::kSrbf, Domain::kSphere, config_of("srbf:lobes=2048"), std::vector<uint8_t>(10, 7)))
            .find("per byte") != std::string::npos);
  // Direction bits 16, sharpness shift 13.
  const auto mix = config_of("mix:lobes=2");
  CHECK(refusal(quantized_blob(ModelKind::kMixture, Domain::kSphere, mix, {0, 0x80, 16, 4, 1, 2, 3}))
            .find("direction bits") != std::string::npos);
  CHECK(refusal(quantized_blob(ModelKind::kMixture, Domain::kSphere, mix, {0, 0x80, 10, 13, 1, 2, 3}))
            .find("sharpness shift") != std::string::npos);
  // A stream of 0xFF bytes is a long unary run: the centre code leaves the code range.
  CHECK(refusal(quantized_blob(ModelKind::kMixture, Domain::kSphere, mix, {0, 0x80, 4, 4, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}))
            .find("direction code") != std::string::npos);
  // Truncated fixed fields.
  CHECK(refusal(quantized_blob(ModelKind::kMixture, Domain::kSphere, mix, {0, 0x80, 10}))
            .find("truncated") != std::string::npos);
  // The largest step with big integers: beyond float range.
  QuantizedLayout layout;
  layout.fixed_centers = true;
  layout.lobes = 1;
  QuantizedMixture q;
  q.step_code = 0xFFFF;
  q.amplitudes = {1 << 20, 0, 0};
  q.offset = {0, 0, 0};
  CHECK(refusal(quantized_blob(ModelKind::kSrbf, Domain::kSphere, config_of("srbf:lobes=1"), encode_quantized(q, layout)))
            .find("beyond float range") != std::string::npos);
}

TEST_CASE("quantized srbf and mix reach the float32 error in at most half the bytes", "[mixture][quantized]") {
  // The bundled sample at 128 x 64 (the fits take a fraction of a second each).
  const SphericalImage& image = apartment(128);
  for (const std::string spec : {"srbf", "mix"}) {
    for (size_t budget : {1024, 2048}) {
      const double f32 = encode(image, spec, budget, Precision::kF32).metrics.rmse;
      const double q = encode(image, spec, budget / 2, Precision::kQuantized).metrics.rmse;
      INFO(spec << ": f32 at " << budget << " bytes rmse " << f32 << ", q at " << budget / 2 << " bytes rmse " << q);
      CHECK(q < f32);
    }
  }
}

TEST_CASE("quantized srbf and mix reach the float32 error in at most half the bytes on real HDR maps", "[mixture][quantized]") {
  if (!testing::have_data()) {
    WARN("skipped: " << testing::data_dir() << " not found");
    return;
  }
  // Maps whose error is not decided by a handful of sun pixels (see docs/quantized.md for
  // blender-sunrise, where 4 pixels hold 99.4 % of the sum of f^2), at 128 x 64.
  for (const char* name : {"pmndrs-sunset", "blender-forest", "pmndrs-city"}) {
    auto image = testing::load_small(testing::data_dir() + "/hdr/" + name + ".exr", 128, 64);
    REQUIRE(image.has_value());
    for (const std::string spec : {"srbf", "mix"}) {
      const double f32 = encode(*image, spec, 1024, Precision::kF32).metrics.rmse;
      const double q = encode(*image, spec, 512, Precision::kQuantized).metrics.rmse;
      INFO(name << " " << spec << ": f32 at 1024 bytes rmse " << f32 << ", q at 512 bytes rmse " << q);
      CHECK(q < f32);
    }
  }
}

TEST_CASE("auto-selection tries srbf and mix in quantized storage too", "[mixture][quantized]") {
  // default_candidates adds NAME@q for every family registered with quantized = true.
  for (Domain domain : {Domain::kSphere, Domain::kHemisphere}) {
    const auto candidates = eval::default_candidates(domain);
    for (const char* name : {"srbf@q", "mix@q"}) {
      INFO(name << " " << to_string(domain));
      CHECK(std::find(candidates.begin(), candidates.end(), name) != candidates.end());
    }
  }
}
