// Golden `cube` blobs (tests/golden/*.sphc) and hostile blobs at the model level (decode_blob).
// (a) the current encoder still produces exactly the frozen bytes; (b) the frozen bytes decode
// to the values the spec says they hold, computed here independently of the encoder.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "codec/codec.h"
#include "core/half.h"
#include "core/point_sets.h"
#include "format/allocation_probe.h"
#include "format/blob.h"
#include "format/crc32.h"
#include "format/golden.h"
#include "grid/grid_model.h"
#include "image/cube_geometry.h"

using namespace sphc;
using namespace sphc::test;

namespace {

std::vector<uint8_t> frame(uint8_t kind, uint8_t packed, const std::vector<uint8_t>& config,
                           const std::vector<uint8_t>& payload) {
  format::ByteWriter w;
  for (char c : std::string("SPHC")) w.u8(static_cast<uint8_t>(c));
  w.u8(1);
  w.u8(kind);
  w.u8(1);
  w.u8(packed);
  w.varint(config.size());
  w.varint(payload.size());
  w.append(config);
  w.append(payload);
  w.u32(format::crc32(w.bytes()));
  return w.take();
}

// The value SPEC.md says support (face, i, j) holds: the solid-angle weighted mean of the
// target's 2 x 2 texels inside it (the area fit), in double.
double expected_support_value(int face, int i, int j, int channel) {
  const int k = kGoldenTargetSize / kGoldenFaceSize;
  double sum = 0, weight = 0;
  for (int jj = j * k; jj < (j + 1) * k; ++jj) {
    for (int ii = i * k; ii < (i + 1) * k; ++ii) {
      const Vec3 d = cube_direction(face, (ii + 0.5) / kGoldenTargetSize, (jj + 0.5) / kGoldenTargetSize);
      const double w = cube_texel_solid_angle(kGoldenTargetSize, ii, jj);
      sum += w * static_cast<float>(golden_function(d, channel));
      weight += w;
    }
  }
  return sum / weight;
}

float read_value(const std::vector<uint8_t>& payload, size_t index, format::Precision p) {
  if (p == format::Precision::kF16) {
    return half_to_float(static_cast<uint16_t>(payload[2 * index] | (payload[2 * index + 1] << 8)));
  }
  uint32_t x = 0;
  for (int b = 0; b < 4; ++b) x |= static_cast<uint32_t>(payload[4 * index + b]) << (8 * b);
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

}  // namespace

TEST_CASE("golden cube blobs: the encoder reproduces the frozen bytes", "[format]") {
  for (const GoldenCase& c : golden_cases()) {
    INFO(c.name);
    const auto encoded = make_golden_blob(c);
    if (update_golden_requested()) {
      write_bytes(golden_path(c), encoded);
      WARN("rewrote " << golden_path(c));
    }
    const auto frozen = read_bytes(golden_path(c));
    REQUIRE_FALSE(frozen.empty());
    CHECK(encoded == frozen);
  }
}

TEST_CASE("golden cube blobs decode to the values of the spec", "[format]") {
  for (const GoldenCase& c : golden_cases()) {
    INFO(c.name);
    const auto bytes = read_bytes(golden_path(c));
    REQUIRE_FALSE(bytes.empty());
    const size_t values = 6 * kGoldenFaceSize * kGoldenFaceSize * c.channels;
    const size_t unit = format::bytes_per_value(c.precision);

    // The frame, field by field.
    REQUIRE(bytes.size() == format::blob_size(1, values * unit));
    CHECK(std::string(bytes.begin(), bytes.begin() + 4) == "SPHC");
    CHECK(bytes[4] == 1);  // format version
    CHECK(bytes[5] == 1);  // kind cube
    CHECK(bytes[6] == 1);  // model version
    CHECK(bytes[7] == ((c.channels - 1) << 4 | static_cast<int>(c.precision) << 2));
    CHECK(bytes[8] == 1);  // config length
    CHECK(bytes[bytes.size() - 4 - values * unit - 1] == kGoldenFaceSize);  // config: face size

    auto blob = format::read_blob(bytes);
    REQUIRE(blob.ok());
    auto decoded = decode_blob(bytes);
    REQUIRE(decoded.ok());
    CHECK(decoded->model->kind() == format::ModelKind::kCube);
    CHECK(decoded->model->channels() == c.channels);
    CHECK(decoded->model->spec() == "cube:size=2,fit=area");
    CHECK(decoded->payload_bytes == values * unit);

    // Payload order: face-major, row j, column i, channel-interleaved.
    const double tolerance = c.precision == format::Precision::kF16 ? 1e-3 : 1e-6;
    const auto& grid = dynamic_cast<const GridModel&>(*decoded->model);
    size_t index = 0;
    for (int face = 0; face < 6; ++face) {
      for (int j = 0; j < kGoldenFaceSize; ++j) {
        for (int i = 0; i < kGoldenFaceSize; ++i) {
          for (int ch = 0; ch < c.channels; ++ch, ++index) {
            const double expected = expected_support_value(face, i, j, ch);
            const float stored = read_value(blob->payload, index, c.precision);
            CHECK(stored == Approx(expected).margin(tolerance));
            CHECK(grid.values()[index] == stored);
          }
        }
      }
    }
    // The model interpolates the stored values: at a texel centre it returns that texel.
    float out[3];
    decoded->model->eval(cube_direction(5, 0.25, 0.75), out);  // face +z, i = 0, j = 1
    for (int ch = 0; ch < c.channels; ++ch) {
      CHECK(out[ch] == Approx(read_value(blob->payload, (5 * 4 + 2) * c.channels + ch, c.precision)).margin(1e-6));
    }
    CHECK(encode_blob(*decoded->model) == bytes);
  }
}

TEST_CASE("decode_blob refuses every truncation and byte change of a golden blob", "[format]") {
  for (const GoldenCase& c : golden_cases()) {
    const auto bytes = read_bytes(golden_path(c));
    REQUIRE_FALSE(bytes.empty());
    for (size_t n = 0; n < bytes.size(); ++n) {
      auto r = decode_blob(std::span<const uint8_t>(bytes).first(n));
      INFO(c.name << " prefix " << n);
      REQUIRE_FALSE(r.ok());
      CHECK(r.status().code() == ErrorCode::kCorruptBlob);
      CHECK_THAT(r.status().message(), Catch::Contains("truncated") || Catch::Contains("magic"));
    }
    for (size_t at = 0; at < bytes.size(); ++at) {
      for (int bit = 0; bit < 8; ++bit) {
        auto changed = bytes;
        changed[at] ^= static_cast<uint8_t>(1u << bit);
        INFO(c.name << " byte " << at << " bit " << bit);
        REQUIRE_FALSE(decode_blob(changed).ok());
      }
    }
  }
}

TEST_CASE("decode_blob: cube config and payload errors behind a valid checksum", "[format]") {
  const uint8_t cube = 1, packed_1ch_f32 = 0x00;
  SECTION("a face size of 4096 with a tiny payload is refused without allocating its 400 MB") {
    format::ByteWriter config;
    config.varint(4096);
    const std::vector<uint8_t> payload(64, 0);
    const auto bytes = frame(cube, 0x20, config.bytes(), payload);  // 3 channels: 6*4096^2*3*4 = 1.2 GB
    AllocationProbe probe;
    auto r = decode_blob(bytes);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.status().message(), Catch::Contains("grid values") && Catch::Contains("bytes but only 64 remain"));
    CHECK(probe.largest() < (1u << 20));
  }
  SECTION("face sizes out of range") {
    for (uint64_t size : {uint64_t{0}, uint64_t{4097}, uint64_t{1} << 40}) {
      format::ByteWriter config;
      config.varint(size);
      auto r = decode_blob(frame(cube, packed_1ch_f32, config.bytes(), std::vector<uint8_t>(24, 0)));
      REQUIRE_FALSE(r.ok());
      CHECK_THAT(r.status().message(), Catch::Contains("face size") && Catch::Contains("out of range [1, 4096]"));
    }
  }
  SECTION("missing, overlong or trailing config") {
    CHECK_THAT(decode_blob(frame(cube, packed_1ch_f32, {}, std::vector<uint8_t>(24, 0))).status().message(),
               Catch::Contains("cube config is truncated"));
    CHECK_THAT(decode_blob(frame(cube, packed_1ch_f32, {0x81, 0x00}, std::vector<uint8_t>(24, 0))).status().message(),
               Catch::Contains("not minimally encoded"));
    CHECK(decode_blob(frame(cube, packed_1ch_f32, {1, 0}, std::vector<uint8_t>(24, 0))).status().message() ==
          "cube config has 1 trailing bytes");
  }
  SECTION("payload one value short or one value long") {
    CHECK_THAT(decode_blob(frame(cube, packed_1ch_f32, {1}, std::vector<uint8_t>(20, 0))).status().message(),
               Catch::Contains("needs 24 bytes but only 20 remain"));
    CHECK(decode_blob(frame(cube, packed_1ch_f32, {1}, std::vector<uint8_t>(28, 0))).status().message() ==
          "cube payload has 4 trailing bytes");
    CHECK(decode_blob(frame(cube, packed_1ch_f32, {1}, std::vector<uint8_t>(24, 0))).ok());
  }
  SECTION("non-finite values") {
    std::vector<uint8_t> payload(24, 0);
    payload[10] = 0xC0;  // value 2 = f32 0x7FC00000 (NaN)
    payload[11] = 0x7F;
    CHECK_THAT(decode_blob(frame(cube, packed_1ch_f32, {1}, payload)).status().message(),
               Catch::Contains("not finite"));
    std::vector<uint8_t> half_payload(12, 0);
    half_payload[5] = 0x7C;  // value 2 = f16 0x7C00 (+Inf)
    CHECK_THAT(decode_blob(frame(cube, 0x04, {1}, half_payload)).status().message(), Catch::Contains("not finite"));
  }
  SECTION("a domain the family does not support") {
    CHECK(decode_blob(frame(cube, 0x01, {1}, std::vector<uint8_t>(24, 0))).status().message() ==
          "cube blob on the hemi domain, which the model does not support");
  }
  SECTION("a newer model version") {
    auto bytes = frame(cube, packed_1ch_f32, {1}, std::vector<uint8_t>(24, 0));
    bytes[6] = 2;
    CHECK(decode_blob(with_fixed_crc(bytes)).status().message() ==
          "cube model version 2 is newer than this build's 1");
  }
}
