// Budgets, blob round trips and hostile payloads of the wavelet families.
#include <catch2/catch.hpp>

#include <cmath>

#include "codec/codec.h"
#include "core/point_sets.h"
#include "format/blob.h"
#include "wavelet_test_util.h"

namespace sphc {
using namespace wavelet_test;

namespace {
SphericalImage peaky_image() {
  // A sun-like HDR peak over a smooth sky, with negative texels.
  const Vec3 sun = normalize(Vec3(0.4, -0.2, 0.6));
  return synthetic_equirect(128, 3, [&](const Vec3& d, float* out) {
    const double lobe = std::exp(300 * (dot(d, sun) - 1)) * 2000;
    for (int c = 0; c < 3; ++c) out[c] = static_cast<float>(lobe + 0.5 + 0.3 * d.z * (c + 1) - 0.05);
  });
}
}  // namespace

TEST_CASE("wavelet blobs: within budget and round trip for many budgets", "[wavelet]") {
  const SphericalImage image = peaky_image();
  const Target target(image, Domain::kSphere);
  for (const char* spec : {"haar:levels=5", "wavelet-linear:levels=5,lift=1", "wavelet-linear:levels=5,lift=0",
                           "wavelet2d:map=cube,basis=cdf97", "wavelet2d:map=octa,basis=haar",
                           "wavelet2d:map=healpix,basis=cdf53"}) {
    for (size_t budget : {400, 777, 1500, 3001, 6000}) {
      for (Precision p : {Precision::kF16, Precision::kF32}) {
        INFO(spec << " budget " << budget << " " << to_string(p));
        auto model = fit_model(spec, target, budget, p);
        const auto blob = encode_blob(*model);
        CHECK(blob.size() == model_blob_size(*model));
        CHECK(blob.size() <= budget);
        CHECK(blob.size() > budget * 8 / 10);  // the budget is used, not wasted
        auto decoded = decode_blob(blob);
        REQUIRE(decoded.ok());
        CHECK(encode_blob(*decoded->model) == blob);
        double worst = 0;
        for (const Vec3& d : golden_ratio_points(200)) {
          float a[3], b[3];
          model->eval(d, a);
          decoded->model->eval(d, b);
          for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(static_cast<double>(a[c] - b[c])) / (1 + std::abs(a[c])));
        }
        CHECK(worst < (p == Precision::kF32 ? 1e-6 : 1e-2));
      }
    }
  }
}

TEST_CASE("wavelet: more bytes give a lower error", "[wavelet]") {
  const SphericalImage image = peaky_image();
  const Target target(image, Domain::kSphere);
  for (const char* spec : {"haar:levels=6", "wavelet-linear:levels=6", "wavelet2d:map=cube,basis=cdf97"}) {
    double previous = 1e300;
    for (size_t budget : {500, 2000, 8000}) {
      auto model = fit_model(spec, target, budget, Precision::kF16);
      double err = 0;
      for (size_t s = 0; s < target.size(); ++s) {
        float v[3];
        model->eval(target.direction(s), v);
        for (int c = 0; c < 3; ++c) err += target.solid_angle(s) * std::pow(v[c] - target.value(s)[c], 2);
      }
      INFO(spec << " budget " << budget << " error " << err);
      CHECK(err < previous);
      previous = err;
    }
  }
}

TEST_CASE("wavelet: a budget below the top level is refused with a message", "[wavelet]") {
  ModelContext context;
  context.budget = 60;
  auto model = Registry::instance().create("haar", context);
  REQUIRE_FALSE(model.ok());
  CHECK(model.status().message().find("too small") != std::string::npos);
}

namespace {

// A haar payload (1 channel, f32) built by hand: 20 face means, roots, nodes.
struct HandTree {
  std::vector<uint64_t> roots = std::vector<uint64_t>(20, 0);
  std::vector<uint64_t> children;  // per node: 0 or first child + 1
  uint64_t announced = 0;          // node count to write (default: children.size())
};

std::vector<uint8_t> haar_payload(const HandTree& t) {
  format::ByteWriter w;
  for (int f = 0; f < 20; ++f) w.f32(1.0f);
  for (uint64_t r : t.roots) w.varint(r);
  w.varint(t.announced ? t.announced : t.children.size());
  for (uint64_t c : t.children) {
    w.varint(c);
    for (int k = 0; k < 3; ++k) w.f32(0.5f);
  }
  return w.take();
}

Status read_haar(const std::vector<uint8_t>& payload, int levels = 4) {
  ModelContext context;
  context.channels = 1;
  format::ByteWriter config;
  config.varint(static_cast<uint64_t>(levels));
  format::ByteReader cr(config.bytes(), "config");
  auto model = Registry::instance().find("haar")->decode(cr, context);
  REQUIRE(model.ok());
  format::ByteReader r(payload, "payload");
  const Status s = model.value()->read_payload(r);
  if (!s.ok()) return s;
  return r.finish();
}

}  // namespace

TEST_CASE("wavelet: hostile trees are refused by read_payload", "[wavelet]") {
  HandTree good;
  good.roots[0] = 1;            // face 0 -> node 0
  good.children = {2, 0, 0, 0, 0};  // node 0 -> children 1..4
  REQUIRE(read_haar(haar_payload(good)).ok());

  auto refused = [](const HandTree& t, const std::string& words, int levels = 4) {
    const Status s = read_haar(haar_payload(t), levels);
    INFO(s.message());
    CHECK_FALSE(s.ok());
    CHECK(s.message().find(words) != std::string::npos);
  };
  HandTree t = good;
  t.children[0] = 3;  // children 2..5 beyond 5 nodes
  refused(t, "beyond");
  t = good;
  t.children[0] = 1;  // node 0 -> itself: a cycle
  refused(t, "cycles");
  t = good;
  t.children[3] = 2;  // node 3 -> node 1: back reference (cycle through the block)
  refused(t, "cycles");
  t = good;
  t.roots[1] = 1;  // two faces share node 0
  refused(t, "two faces");
  t = good;
  t.roots[0] = 9;  // root out of range
  refused(t, "root of face");
  t = good;
  t.children.push_back(0);  // node 5 unreachable
  refused(t, "not reachable");
  t = good;
  t.roots[1] = 2;  // node 1 is both a child and a root
  refused(t, "two parents");
  refused(good, "levels", 1);  // children below a one-level model
  t = good;
  t.announced = uint64_t{1} << 40;  // a huge count with a few bytes: no allocation
  refused(t, "wavelet tree nodes");

  // Every truncated prefix is refused, none crashes.
  const auto bytes = haar_payload(good);
  for (size_t n = 0; n < bytes.size(); ++n) {
    CHECK_FALSE(read_haar(std::vector<uint8_t>(bytes.begin(), bytes.begin() + n)).ok());
  }
}

TEST_CASE("wavelet2d: hostile coefficient lists are refused", "[wavelet]") {
  ModelContext context;
  context.channels = 1;
  auto decode = [&](uint64_t size, const std::vector<uint8_t>& payload) -> Status {
    format::ByteWriter config;
    config.u8(1);
    config.u8(2);
    config.varint(size);
    format::ByteReader cr(config.bytes(), "config");
    auto model = Registry::instance().find("wavelet2d")->decode(cr, context);
    if (!model.ok()) return model.status();
    format::ByteReader r(payload, "payload");
    const Status s = model.value()->read_payload(r);
    return s.ok() ? r.finish() : s;
  };
  auto payload = [](std::vector<uint64_t> gaps, uint64_t announced) {
    format::ByteWriter w;
    w.varint(announced);
    for (uint64_t g : gaps) w.varint(g);
    for (size_t i = 0; i < gaps.size(); ++i) w.f32(1.0f);
    return w.take();
  };
  CHECK(decode(4, payload({0, 5, 2}, 3)).ok());
  CHECK_FALSE(decode(4, payload({0, 5, 200}, 3)).ok());          // index beyond 6 * 16
  CHECK_FALSE(decode(4, payload({0}, uint64_t{1} << 50)).ok());   // huge count
  CHECK_FALSE(decode(4, payload({0, 1}, 97)).ok());               // more than the charts hold
  CHECK_FALSE(decode(3, payload({0}, 1)).ok());                   // not a power of two
  CHECK_FALSE(decode(1024, payload({0}, 1)).ok());                // more than 2^20 texels
}
}  // namespace sphc
