// wavelet2d q charts beyond 2^20 texels (Model_Version 3): allowed only as far as the payload
// pays for them (2^20 + 256 texels per payload byte), by the encoder and the decoder alike.
#include <catch2/catch.hpp>

#include <cmath>

#include "codec/codec.h"
#include "format/allocation_probe.h"
#include "format/blob.h"
#include "wavelet_test_util.h"

namespace sphc {
using namespace wavelet_test;

namespace {
// A one-channel wavelet2d blob with this config and a payload of zeros.
std::vector<uint8_t> forged(uint8_t map, uint64_t size, size_t payload_bytes, Precision precision = Precision::kQuantized) {
  format::Blob blob;
  blob.header.format_version = 2;
  blob.header.kind = ModelKind::kWavelet2d;
  blob.header.model_version = size > 256 ? 3 : 1;  // the lowest version that allows the chart
  blob.header.precision = precision;
  blob.header.channels = 1;
  format::ByteWriter config;
  config.u8(map);
  config.u8(2);  // cdf97
  config.varint(size);
  blob.config = config.bytes();
  blob.payload.assign(payload_bytes, 0);
  return format::write_blob(blob);
}
}  // namespace

TEST_CASE("wavelet2d q: a forged big chart with a small payload is refused before allocating", "[wavelet][quantized]") {
  const uint8_t cube = 1;
  SECTION("6 x 1024^2 texels in 64 bytes") {
    const auto bytes = forged(cube, 1024, 64);
    test::AllocationProbe probe;
    auto r = decode_blob(bytes);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.status().message(), Catch::Contains("6291456 texels in a quantized payload of 64 bytes"));
    CHECK(probe.largest() < (size_t{1} << 16));
  }
  SECTION("6 x 512^2 texels need 2048 payload bytes: 2047 are refused, 2048 decode") {
    auto refused = decode_blob(forged(cube, 512, 2047));
    REQUIRE_FALSE(refused.ok());
    CHECK_THAT(refused.status().message(), Catch::Contains("1572864 texels") && Catch::Contains("per payload byte"));
    auto decoded = decode_blob(forged(cube, 512, 2048));
    INFO(decoded.status().message());
    CHECK(decoded.ok());
  }
  SECTION("charts up to 2^20 texels decode with any payload, as the first quantized encoders wrote them") {
    CHECK(decode_blob(forged(cube, 256, 3)).ok());
  }
  SECTION("float payloads keep the 2^20 cap") {
    auto r = decode_blob(forged(cube, 512, 4096, Precision::kF32));
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.status().message(), Catch::Contains("at most 2^20 texels"));
  }
}

TEST_CASE("wavelet2d q: the encoder keeps a 2^21-texel chart only where the payload pays for it", "[wavelet][quantized]") {
  // 2048 x 1024 pixels: map=polar at the input's resolution is 2 x 1024^2 texels.
  const SphericalImage image = synthetic_equirect(2048, 1, [](const Vec3& d, float* out) {
    out[0] = static_cast<float>(0.5 + 0.3 * d.z + 0.2 * std::sin(40 * d.x) * std::cos(30 * d.y));
  });
  const Target target(image, Domain::kSphere);
  for (size_t budget : {size_t{1000}, size_t{12000}}) {
    INFO("budget " << budget);
    auto model = fit_model("wavelet2d:map=polar", target, budget, Precision::kQuantized);
    const auto blob = encode_blob(*model);
    CHECK(blob.size() <= budget);
    auto decoded = decode_blob(blob);
    INFO(decoded.status().message());
    REQUIRE(decoded.ok());
    const int size = model->describe()["size"].get<int>();
    // 1000 B pay for 2^20 + 256 * 1000 texels: not for 2 x 1024^2, so 2 x 512^2. (Every new
    // quantized blob is version 4, which allows both.)
    CHECK(size == (budget == 1000 ? 512 : 1024));
    CHECK(decoded->header.model_version == 4);
  }
  // An explicit size the budget cannot pay for is refused with the reason.
  auto model = make_model("wavelet2d:map=polar,size=1024", 1, 1000, Precision::kQuantized);
  const Status s = model->fit(target, FitOptions{}, nullptr);
  REQUIRE_FALSE(s.ok());
  CHECK_THAT(s.message(), Catch::Contains("texels need a payload of at least 4096 bytes"));
}

}  // namespace sphc
