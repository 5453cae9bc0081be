#include "format/bytes.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "core/half.h"

namespace sphc::format {

void ByteWriter::u16(uint16_t v) {
  u8(static_cast<uint8_t>(v));
  u8(static_cast<uint8_t>(v >> 8));
}
void ByteWriter::u32(uint32_t v) {
  for (int i = 0; i < 4; ++i) u8(static_cast<uint8_t>(v >> (8 * i)));
}
void ByteWriter::f32(float v) {
  uint32_t x;
  std::memcpy(&x, &v, 4);
  u32(x);
}
void ByteWriter::f16(float v) { u16(float_to_half(v)); }
void ByteWriter::value(float v, Precision precision) {
  if (precision == Precision::kF32) f32(v);
  else f16(std::clamp(v, -65504.0f, 65504.0f));
}

float stored_value(float v, Precision precision) {
  if (precision == Precision::kF32) return v;
  return half_to_float(float_to_half(std::clamp(v, -65504.0f, 65504.0f)));
}

void ByteWriter::varint(uint64_t v) {
  while (v >= 0x80) {
    u8(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  u8(static_cast<uint8_t>(v));
}

size_t varint_size(uint64_t v) {
  size_t n = 1;
  while (v >= 0x80) { v >>= 7; ++n; }
  return n;
}

bool ByteReader::need(size_t n) {
  if (!status_.ok()) return false;
  if (remaining() < n) {
    truncated_ = true;
    status_ = Status::Corrupt(what_ + " is truncated: needed " + std::to_string(n) + " more bytes at offset " +
                              std::to_string(pos_) + ", " + std::to_string(remaining()) + " left");
    return false;
  }
  return true;
}

uint8_t ByteReader::u8() { return need(1) ? bytes_[pos_++] : 0; }
uint16_t ByteReader::u16() {
  if (!need(2)) return 0;
  const uint16_t v = static_cast<uint16_t>(bytes_[pos_] | (bytes_[pos_ + 1] << 8));
  pos_ += 2;
  return v;
}
uint32_t ByteReader::u32() {
  if (!need(4)) return 0;
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(bytes_[pos_ + i]) << (8 * i);
  pos_ += 4;
  return v;
}
float ByteReader::f32() {
  const uint32_t x = u32();
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}
float ByteReader::f16() { return half_to_float(u16()); }
float ByteReader::value(Precision precision) { return precision == Precision::kF32 ? f32() : f16(); }
uint64_t ByteReader::varint() {
  uint64_t v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    const uint8_t b = u8();
    if (!ok()) return 0;
    if (shift == 63 && b > 1) break;
    v |= static_cast<uint64_t>(b & 0x7F) << shift;
    if ((b & 0x80) == 0) {
      // A final zero byte after the first adds nothing: an overlong encoding. Refusing it keeps
      // one value one encoding, so decode -> encode reproduces the blob byte for byte.
      if (b == 0 && shift > 0) {
        fail("varint is not minimally encoded");
        return 0;
      }
      return v;
    }
  }
  fail("varint is longer than 64 bits");
  return 0;
}
std::span<const uint8_t> ByteReader::take(size_t n) {
  if (!need(n)) return {};
  auto s = bytes_.subspan(pos_, n);
  pos_ += n;
  return s;
}
bool ByteReader::remaining_at_least(uint64_t count, size_t unit, const char* field) {
  if (!status_.ok()) return false;
  if (unit != 0 && count > remaining() / unit) {
    status_ = Status::Corrupt(what_ + ": " + field + " = " + std::to_string(count) + " needs " +
                              (count > std::numeric_limits<uint64_t>::max() / unit
                                   ? std::string("more")
                                   : std::to_string(count * unit)) +
                              " bytes but only " + std::to_string(remaining()) + " remain");
    return false;
  }
  return true;
}
void ByteReader::fail(const std::string& message) {
  if (status_.ok()) status_ = Status::Corrupt(what_ + ": " + message);
}
Status ByteReader::finish(bool must_be_empty) const {
  if (!status_.ok()) return status_;
  if (must_be_empty && remaining() != 0) {
    return Status::Corrupt(what_ + " has " + std::to_string(remaining()) + " trailing bytes");
  }
  return Status::Ok();
}

}  // namespace sphc::format
