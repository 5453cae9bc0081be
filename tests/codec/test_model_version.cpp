// The header's model version is part of the one encoding of a model (SPEC.md): a blob carries
// the lowest version that can hold its config, so a blob whose version is older than its
// config needs is refused, not decoded and re-encoded to other bytes. Found by libFuzzer: a
// wavelet2d polar blob (polar needs version 2) relabelled as version 1.
#include <catch2/catch.hpp>

#include "codec/codec.h"
#include "codec/encode.h"
#include "format/crc32.h"

namespace sphc {

TEST_CASE("decode_blob refuses a model version older than the config needs", "[format]") {
  SphericalImage image = SphericalImage::equirect(64, 32, 3);
  image.fill([](const Vec3& d, float* o) {
    o[0] = static_cast<float>(1 + d.z);
    o[1] = static_cast<float>(1 + d.x * d.y);
    o[2] = 0.5f;
  });
  EncodeOptions options;
  options.spec = "wavelet2d:map=polar";
  options.context.budget = 200;
  options.context.precision = Precision::kQuantized;
  auto encoded = encode_image(image, options);
  REQUIRE(encoded.ok());
  std::vector<uint8_t> bytes = encoded->blob;
  REQUIRE(decode_blob(bytes).ok());
  constexpr size_t kModelVersionOffset = 6;  // magic (4), format version, model kind
  REQUIRE(bytes[kModelVersionOffset] == 4);  // quantized wavelet2d: the neighbourhood contexts
  // As version 1 the payload reads with the parent contexts, and polar needs version 2.
  bytes[kModelVersionOffset] = 1;
  const uint32_t crc = format::crc32(std::span<const uint8_t>(bytes).first(bytes.size() - 4));
  for (int i = 0; i < 4; ++i) bytes[bytes.size() - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
  auto decoded = decode_blob(bytes);
  REQUIRE_FALSE(decoded.ok());
  CHECK_THAT(decoded.status().message(), Catch::Contains("model version 1") && Catch::Contains("needs version 2"));
}

}  // namespace sphc
