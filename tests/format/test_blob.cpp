// The blob frame (format/blob.h, SPEC.md "Frame"): what a reader accepts and what it refuses.
#include <catch2/catch.hpp>

#include <string>

#include "format/allocation_probe.h"
#include "format/blob.h"
#include "format/bytes.h"
#include "format/crc32.h"
#include "format/golden.h"

using namespace sphc;
using namespace sphc::format;

namespace {

Blob sample_blob() {
  Blob b;
  b.header.kind = ModelKind::kHealpix;
  b.header.model_version = 3;
  b.header.domain = Domain::kHemisphere;
  b.header.channels = 4;
  b.header.precision = Precision::kF16;
  b.config = {7, 8, 9};
  for (int i = 0; i < 200; ++i) b.payload.push_back(static_cast<uint8_t>(i * 37));
  return b;
}

std::vector<uint8_t> golden_cube_blob() {
  const auto cases = test::golden_cases();
  auto bytes = test::read_bytes(test::golden_path(cases.back()));
  REQUIRE_FALSE(bytes.empty());
  return bytes;
}

// A frame header by hand, as SPEC.md lays it out, without write_blob.
std::vector<uint8_t> header_bytes(uint8_t kind, uint8_t packed, uint64_t config_len, uint64_t payload_len) {
  ByteWriter w;
  for (char c : std::string("SPHC")) w.u8(static_cast<uint8_t>(c));
  w.u8(1);
  w.u8(kind);
  w.u8(1);
  w.u8(packed);
  w.varint(config_len);
  w.varint(payload_len);
  return w.take();
}

}  // namespace

TEST_CASE("blob frame round trip keeps every header field, config and payload", "[format]") {
  const Blob b = sample_blob();
  const auto bytes = write_blob(b);
  CHECK(bytes.size() == blob_size(b.config.size(), b.payload.size()));
  CHECK(blob_overhead(3, 200) == bytes.size() - b.payload.size());
  CHECK(blob_overhead(3) == blob_size(3, 0));
  CHECK(blob_overhead(3, 127) == blob_overhead(3));      // 1-byte payload length
  CHECK(blob_overhead(3, 128) == blob_overhead(3) + 1);  // 2-byte payload length
  auto back = read_blob(bytes);
  REQUIRE(back.ok());
  CHECK(back->header.format_version == 1);
  CHECK(back->header.kind == ModelKind::kHealpix);
  CHECK(back->header.model_version == 3);
  CHECK(back->header.domain == Domain::kHemisphere);
  CHECK(back->header.channels == 4);
  CHECK(back->header.precision == Precision::kF16);
  CHECK(back->config == b.config);
  CHECK(back->payload == b.payload);
  CHECK(write_blob(back.value()) == bytes);
}

TEST_CASE("blob frame matches the byte layout of SPEC.md", "[format]") {
  const Blob b = sample_blob();
  const auto bytes = write_blob(b);
  // packed: domain 1 | precision 1 << 2 | (channels - 1) 3 << 4 = 0x35
  auto expected = header_bytes(static_cast<uint8_t>(ModelKind::kHealpix), 0x35, 3, 200);
  expected[6] = 3;  // model version
  REQUIRE(expected.size() == 11);  // 8 fixed bytes, 1-byte config length, 2-byte payload length
  CHECK(expected[9] == 0xC8);
  CHECK(expected[10] == 0x01);
  expected.insert(expected.end(), b.config.begin(), b.config.end());
  expected.insert(expected.end(), b.payload.begin(), b.payload.end());
  expected.resize(expected.size() + 4);
  CHECK(test::with_fixed_crc(expected) == bytes);
  // The CRC is stored little-endian and covers everything before it.
  const uint32_t crc = crc32(std::span<const uint8_t>(bytes).first(bytes.size() - 4));
  CHECK(bytes[bytes.size() - 4] == static_cast<uint8_t>(crc));
  CHECK(bytes.back() == static_cast<uint8_t>(crc >> 24));
}

TEST_CASE("every truncated prefix of a golden blob is refused as truncated", "[format]") {
  const auto bytes = golden_cube_blob();
  for (size_t n = 0; n < bytes.size(); ++n) {
    auto r = read_blob(std::span<const uint8_t>(bytes).first(n));
    INFO("prefix of " << n << " bytes");
    REQUIRE_FALSE(r.ok());
    CHECK(r.status().code() == ErrorCode::kCorruptBlob);
    CHECK_THAT(r.status().message(), Catch::StartsWith("truncated blob"));
  }
}

TEST_CASE("every single-byte change of a golden blob is refused", "[format]") {
  const auto bytes = golden_cube_blob();
  size_t by_checksum = 0, by_header = 0;
  for (size_t at = 0; at < bytes.size(); ++at) {
    for (int x = 1; x < 256; ++x) {
      auto changed = bytes;
      changed[at] ^= static_cast<uint8_t>(x);
      auto r = read_blob(changed);
      INFO("byte " << at << " xor " << x);
      REQUIRE_FALSE(r.ok());
      const std::string& m = r.status().message();
      if (m == "checksum mismatch: the blob is corrupt") {
        ++by_checksum;
      } else {
        ++by_header;
        // Only the fields read before the checksum have their own messages.
        CHECK(at < 11);
        const bool known = m.rfind("not an sphc blob", 0) == 0 || m.rfind("unsupported format version", 0) == 0 ||
                           m.rfind("truncated blob", 0) == 0 || m.find("trailing bytes") != std::string::npos ||
                           m.rfind("bad blob header", 0) == 0;
        CHECK(known);
      }
    }
  }
  CHECK(by_checksum > 0);
  CHECK(by_header > 0);
}

TEST_CASE("blob reader: trailing bytes have their own message", "[format]") {
  auto bytes = write_blob(sample_blob());
  const size_t size = bytes.size();
  bytes.push_back(0);
  bytes.push_back(0);
  auto r = read_blob(bytes);
  REQUIRE_FALSE(r.ok());
  CHECK(r.status().message() == "2 trailing bytes after the blob's " + std::to_string(size) + " bytes");
}

TEST_CASE("blob reader: bad magic", "[format]") {
  auto bytes = write_blob(sample_blob());
  bytes[3] = 'D';
  auto r = read_blob(bytes);
  REQUIRE_FALSE(r.ok());
  CHECK(r.status().message() == "not an sphc blob: bad magic (expected \"SPHC\")");
  const std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  CHECK_THAT(read_blob(png).status().message(), Catch::Contains("bad magic"));
  const std::vector<uint8_t> short_other = {'X', 'Y'};
  CHECK_THAT(read_blob(short_other).status().message(), Catch::Contains("bad magic"));
  CHECK_THAT(read_blob({}).status().message(), Catch::StartsWith("truncated blob"));
}

TEST_CASE("blob reader: unsupported format versions", "[format]") {
  for (uint8_t version : {uint8_t{0}, uint8_t{3}, uint8_t{255}}) {
    auto bytes = write_blob(sample_blob());
    bytes[4] = version;
    auto r = read_blob(test::with_fixed_crc(bytes));
    REQUIRE_FALSE(r.ok());
    CHECK(r.status().message() ==
          "unsupported format version " + std::to_string(version) + " (this build reads versions 1 to 2)");
  }
  // Version 2 frames read like version 1 ones (it adds the quantized precision only).
  auto bytes = write_blob(sample_blob());
  bytes[4] = 2;
  CHECK(read_blob(test::with_fixed_crc(bytes)).ok());
}

TEST_CASE("blob reader: unknown model kind with a valid checksum", "[format]") {
  Blob b = sample_blob();
  b.header.kind = static_cast<ModelKind>(200);
  const auto bytes = write_blob(b);  // write_blob frames any kind; the checksum is valid
  auto r = read_blob(bytes);
  REQUIRE_FALSE(r.ok());
  CHECK(r.status().message() == "unknown model kind 200 (this build may be older than the blob)");
  // Gaps in the pinned table are unknown too.
  for (uint8_t kind : {uint8_t{0}, uint8_t{10}, uint8_t{25}, uint8_t{42}, uint8_t{63}}) {
    auto bytes2 = write_blob(b);
    bytes2[5] = kind;
    CHECK_THAT(read_blob(test::with_fixed_crc(bytes2)).status().message(), Catch::StartsWith("unknown model kind"));
  }
}

TEST_CASE("model kind table is pinned", "[format]") {
  // SPEC.md's table; renumbering any of these breaks every stored blob of that kind.
  const std::pair<int, const char*> pinned[] = {
      {1, "cube"},   {2, "polar"},          {3, "polar-ea"}, {4, "hemi"},      {5, "octa"},
      {6, "tetra"},  {7, "icosa"},          {8, "healpix"},  {9, "isocube"},   {20, "sh"},
      {21, "hsh"},   {22, "hbasis"},        {23, "zernike"}, {24, "makhotkin"}, {40, "srbf"},
      {41, "mix"},   {60, "haar"},          {61, "wavelet-linear"}, {62, "wavelet2d"}};
  int known = 0;
  for (int v = 0; v < 256; ++v) known += is_known_model_kind(static_cast<uint8_t>(v)) ? 1 : 0;
  CHECK(known == 19);
  for (const auto& [value, name] : pinned) {
    INFO(name);
    CHECK(is_known_model_kind(static_cast<uint8_t>(value)));
    CHECK(to_string(static_cast<ModelKind>(value)) == name);
    CHECK(model_kind_from_string(name) == static_cast<ModelKind>(value));
  }
}

TEST_CASE("blob reader: reserved bits, unknown domain and precision, model version 0", "[format]") {
  const auto good = write_blob(sample_blob());
  auto with_packed = [&](uint8_t packed) {
    auto bytes = good;
    bytes[7] = packed;
    return read_blob(test::with_fixed_crc(bytes));
  };
  CHECK(with_packed(0x35 | 0x40).status().message() == "reserved header bits are set");
  CHECK(with_packed(0x35 | 0x80).status().message() == "reserved header bits are set");
  CHECK(with_packed(0x36).status().message() == "unknown domain 2");
  CHECK(with_packed(0x37).status().message() == "unknown domain 3");
  // Precision 2 (quantized) exists from format version 2 on; the sample is version 1.
  CHECK(with_packed(0x39).status().message() == "storage precision 2 (quantized) needs format version 2, the blob says 1");
  CHECK(with_packed(0x3D).status().message() == "unknown storage precision 3");
  CHECK(with_packed(0x05).ok());  // one channel
  auto bytes = good;
  bytes[6] = 0;
  CHECK(read_blob(test::with_fixed_crc(bytes)).status().message() == "model version 0 is invalid");
}

TEST_CASE("blob reader: hostile lengths are refused before any allocation", "[format]") {
  const uint64_t hostile[][2] = {{1ull << 60, 0}, {0, 1ull << 60}, {1ull << 62, 1ull << 62},
                                 {~0ull, ~0ull}, {~0ull - 3, 1}, {5, ~0ull - 4}};
  for (const auto& lengths : hostile) {
    auto bytes = header_bytes(1, 0x20, lengths[0], lengths[1]);
    bytes.insert(bytes.end(), {2, 0, 0, 0, 0, 0, 0, 0});  // a little body and 4 checksum bytes
    INFO("config " << lengths[0] << ", payload " << lengths[1]);
    test::AllocationProbe probe;
    auto r = read_blob(bytes);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.status().message(), Catch::StartsWith("truncated blob: the header announces"));
    CHECK(probe.largest() < 1024);
  }
  // An over-wide length is a header error, not a truncation.
  std::vector<uint8_t> wide = header_bytes(1, 0x20, 0, 0);
  wide.resize(8);
  for (int i = 0; i < 10; ++i) wide.push_back(0xFF);
  wide.push_back(0x01);
  wide.insert(wide.end(), 8, 0);
  CHECK_THAT(read_blob(wide).status().message(), Catch::StartsWith("bad blob header") && Catch::Contains("64 bits"));
  // So is an overlong one: one value, one encoding.
  std::vector<uint8_t> overlong = header_bytes(1, 0x20, 0, 0);
  overlong.resize(8);
  overlong.insert(overlong.end(), {0x80, 0x00, 0x00, 0, 0, 0, 0});
  CHECK_THAT(read_blob(test::with_fixed_crc(overlong)).status().message(), Catch::Contains("not minimally encoded"));
}
