// ByteWriter / ByteReader (format/bytes.h) and the CRC-32 of the frame.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "format/bytes.h"
#include "format/crc32.h"

using namespace sphc;
using namespace sphc::format;

namespace {
std::span<const uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}
}  // namespace

TEST_CASE("crc32 matches the IEEE check value and zlib's empty input", "[format]") {
  CHECK(crc32(as_bytes("123456789")) == 0xCBF43926u);  // the standard CRC-32 check value
  CHECK(crc32({}) == 0u);
  CHECK(crc32(as_bytes("The quick brown fox jumps over the lazy dog")) == 0x414FA339u);
}

TEST_CASE("fixed-width fields are little-endian", "[format]") {
  ByteWriter w;
  w.u16(0x1234);
  w.u32(0xA1B2C3D4u);
  w.f32(1.0f);    // 0x3F800000
  w.f16(-2.0f);   // 0xC000
  const std::vector<uint8_t> expected = {0x34, 0x12, 0xD4, 0xC3, 0xB2, 0xA1, 0x00, 0x00, 0x80, 0x3F, 0x00, 0xC0};
  CHECK(w.bytes() == expected);
  ByteReader r(w.bytes(), "fields");
  CHECK(r.u16() == 0x1234);
  CHECK(r.u32() == 0xA1B2C3D4u);
  CHECK(r.f32() == 1.0f);
  CHECK(r.f16() == -2.0f);
  CHECK(r.finish().ok());
}

TEST_CASE("varints are LEB128, round trip and report their size", "[format]") {
  const uint64_t values[] = {0, 1, 127, 128, 300, 16383, 16384, (1ull << 32) - 1, 1ull << 60,
                             std::numeric_limits<uint64_t>::max()};
  for (uint64_t v : values) {
    ByteWriter w;
    w.varint(v);
    CHECK(w.size() == varint_size(v));
    ByteReader r(w.bytes(), "varint");
    CHECK(r.varint() == v);
    CHECK(r.finish().ok());
  }
  ByteWriter w;
  w.varint(300);
  CHECK(w.bytes() == std::vector<uint8_t>{0xAC, 0x02});
  CHECK(varint_size(std::numeric_limits<uint64_t>::max()) == 10);
}

TEST_CASE("varint readers refuse overlong and over-wide encodings", "[format]") {
  SECTION("a trailing zero group is an overlong encoding") {
    const std::vector<uint8_t> overlong = {0x81, 0x00};  // 1 written in two bytes
    ByteReader r(overlong, "config");
    r.varint();
    CHECK_FALSE(r.ok());
    CHECK_FALSE(r.truncated());
    CHECK_THAT(r.status().message(), Catch::Contains("not minimally encoded"));
  }
  SECTION("more than 64 bits") {
    std::vector<uint8_t> wide(10, 0xFF);
    wide.push_back(0x01);
    ByteReader r(wide, "config");
    r.varint();
    CHECK_FALSE(r.ok());
    CHECK_THAT(r.status().message(), Catch::Contains("longer than 64 bits"));
    const std::vector<uint8_t> top = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x02};
    ByteReader r2(top, "config");
    r2.varint();
    CHECK_FALSE(r2.ok());
  }
  SECTION("a varint cut short is truncation") {
    const std::vector<uint8_t> cut = {0x80, 0x80};
    ByteReader r(cut, "config");
    r.varint();
    CHECK_FALSE(r.ok());
    CHECK(r.truncated());
    CHECK_THAT(r.status().message(), Catch::Contains("truncated"));
  }
}

TEST_CASE("ByteReader never reads past its end and keeps the first error", "[format]") {
  const std::vector<uint8_t> three = {1, 2, 3};
  ByteReader r(three, "payload");
  CHECK(r.u16() == 0x0201);
  CHECK(r.u32() == 0u);  // only one byte left: fails, returns zero, consumes nothing
  CHECK_FALSE(r.ok());
  CHECK(r.truncated());
  const std::string first = r.status().message();
  CHECK_THAT(first, Catch::Contains("payload is truncated") && Catch::Contains("offset 2"));
  CHECK(r.u8() == 0);  // sticky: later reads fail too
  r.fail("some later problem");
  CHECK(r.status().message() == first);
  CHECK(r.take(1).empty());
}

TEST_CASE("ByteReader::finish reports trailing bytes with their own message", "[format]") {
  const std::vector<uint8_t> bytes = {1, 2, 3, 4};
  ByteReader r(bytes, "cube payload");
  r.u16();
  const Status s = r.finish();
  CHECK_FALSE(s.ok());
  CHECK(s.code() == ErrorCode::kCorruptBlob);
  CHECK(s.message() == "cube payload has 2 trailing bytes");
  CHECK(r.finish(false).ok());
}

TEST_CASE("remaining_at_least is overflow-safe", "[format]") {
  const std::vector<uint8_t> bytes(16, 0);
  {
    ByteReader r(bytes, "payload");
    CHECK(r.remaining_at_least(4, 4, "values"));
    CHECK(r.remaining_at_least(16, 1, "values"));
    CHECK(r.remaining_at_least(0, 8, "values"));
    CHECK(r.ok());
  }
  {
    // 2^62 * 4 wraps to 0 in 64-bit arithmetic: a naive count * unit <= remaining would pass.
    ByteReader r(bytes, "payload");
    CHECK_FALSE(r.remaining_at_least(1ull << 62, 4, "values"));
    CHECK_THAT(r.status().message(), Catch::Contains("values = 4611686018427387904") && Catch::Contains("more"));
  }
  {
    ByteReader r(bytes, "payload");
    CHECK_FALSE(r.remaining_at_least(std::numeric_limits<uint64_t>::max(), 8, "values"));
  }
  {
    ByteReader r(bytes, "payload");
    CHECK_FALSE(r.remaining_at_least(5, 4, "values"));  // 20 > 16
    CHECK_THAT(r.status().message(), Catch::Contains("needs 20 bytes but only 16 remain"));
  }
  {
    ByteReader r(bytes, "payload");
    r.take(10);
    CHECK_FALSE(r.remaining_at_least(7, 1, "values"));  // counts what is left, not the size
  }
}

TEST_CASE("f16 fields round trip every finite half exactly", "[format]") {
  for (uint32_t h = 0; h < 0x10000u; ++h) {
    if ((h & 0x7C00u) == 0x7C00u) continue;  // Inf and NaN are not payload values
    ByteWriter w;
    w.u16(static_cast<uint16_t>(h));
    ByteReader r(w.bytes(), "f16");
    const float f = r.f16();
    ByteWriter back;
    back.f16(f);
    REQUIRE(back.bytes() == w.bytes());
  }
}
