// The srbf and mix families behind the Model interface: specs, budgets, blobs, hard maps.
#include <catch2/catch.hpp>
#include <cmath>

#include "codec/codec.h"
#include "codec/encode.h"
#include "mixture/mixture_model.h"
#include "mixture_test_util.h"
#include "model/registry.h"

using namespace sphc;
using namespace sphc::mixture;

namespace {
SphericalImage smooth_map(int w, int h, int ch) {
  SphericalImage img = SphericalImage::equirect(w, h, ch);
  img.fill([&](const Vec3& d, float* out) {
    for (int c = 0; c < ch; ++c) out[c] = static_cast<float>(0.5 + 2.0 * std::exp(8 * (d.z - 1)) + 0.3 * d.x * (c + 1));
  });
  return img;
}
}  // namespace

TEST_CASE("mixture blobs round-trip in f32 and f16 and reject truncation", "[mixture]") {
  const SphericalImage img = smooth_map(64, 32, 3);
  for (const char* spec : {"mix:kernel=ggx-aniso,lobes=4,fit=em", "srbf:kernel=abel-poisson,lobes=20,centers=hammersley",
                           "mix:kernel=asg,lobes=3,fit=lsq,nonneg=1"}) {
    for (Precision p : {Precision::kF32, Precision::kF16}) {
      EncodeOptions eo;
      eo.spec = spec;
      eo.context.precision = p;
      auto r = encode_image(img, eo);
      INFO(spec);
      REQUIRE(r.ok());
      auto back = decode_blob(r->blob);
      REQUIRE(back.ok());
      CHECK(back->model->spec() == r->spec);
      float a[3], b[3];
      for (const Vec3& d : {Vec3(0, 0, 1), normalize(Vec3(1, -2, 0.3))}) {
        r->model->eval(d, a);
        back->model->eval(d, b);
        for (int c = 0; c < 3; ++c) CHECK(b[c] == Approx(a[c]).epsilon(p == Precision::kF32 ? 1e-6 : 2e-2).margin(1e-3));
      }
      CHECK(r->metrics.rmse < 0.5);
      for (size_t cut = 0; cut < r->blob.size(); cut += std::max<size_t>(1, r->blob.size() / 23)) {
        const std::vector<uint8_t> prefix(r->blob.begin(), r->blob.begin() + cut);
        CHECK(!decode_blob(prefix).ok());
      }
    }
  }
}

TEST_CASE("the lobe count follows the byte budget", "[mixture]") {
  ModelContext ctx;
  ctx.channels = 3;
  ctx.budget = 256;
  auto mix = Registry::instance().create("mix:kernel=cos,fit=reduce-em", ctx);
  REQUIRE(mix.ok());
  const size_t bytes = model_blob_size(*mix.value());
  CHECK(bytes <= 256);
  auto* m = dynamic_cast<MixtureModel*>(mix.value().get());
  REQUIRE(m != nullptr);
  // One more lobe (6 values of 4 bytes) would not fit.
  CHECK(bytes + 4 * m->values_per_lobe() > 256);
  auto srbf = Registry::instance().create("srbf:kernel=cos", ctx);
  REQUIRE(srbf.ok());
  CHECK(dynamic_cast<MixtureModel*>(srbf.value().get())->config().lobes >= 2 * m->config().lobes);
  CHECK(!Registry::instance().create("srbf:kernel=kent,lobes=4", ctx).ok());
  CHECK(!Registry::instance().create("mix:kernel=vmf,fit=magic", ctx).ok());
  CHECK(!Registry::instance().create("mix:kernel=vmf,lobes=4,colour=1", ctx).ok());
}

TEST_CASE("zero, constant and negative maps fit without NaN", "[mixture]") {
  for (int kind = 0; kind < 3; ++kind) {
    SphericalImage img = SphericalImage::equirect(48, 24, 3);
    img.fill([&](const Vec3& d, float* out) {
      for (int c = 0; c < 3; ++c) out[c] = kind == 0 ? 0.0f : kind == 1 ? 2.5f : static_cast<float>(d.x - 0.2);
    });
    for (const char* spec : {"mix:kernel=vmf,lobes=4,fit=reduce-em", "mix:kernel=cos,lobes=4,fit=em",
                             "mix:kernel=gauss,lobes=3,fit=ceres", "srbf:kernel=cos,lobes=12"}) {
      for (Domain dom : {Domain::kSphere, Domain::kHemisphere}) {
        EncodeOptions eo;
        eo.spec = spec;
        eo.context.domain = dom;
        auto r = encode_image(img, eo);
        INFO(spec << " map " << kind);
        REQUIRE(r.ok());
        CHECK(std::isfinite(r->metrics.rmse));
        if (kind < 2) CHECK(r->metrics.rmse < 1e-4);
      }
    }
  }
}
