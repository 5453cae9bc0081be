// Little-endian byte writer and a bounds-checked reader for blob payloads.
// The reader never reads past its end: a failed read sets a sticky error and returns zeros,
// so decoders can read a whole record and check ok() once. Counts that size an allocation must
// go through remaining_at_least() first, so a hostile count cannot make the decoder allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/status.h"
#include "format/model_kind.h"

namespace sphc::format {

class ByteWriter {
 public:
  void u8(uint8_t v) { bytes_.push_back(v); }
  void u16(uint16_t v);
  void u32(uint32_t v);
  void f32(float v);
  void f16(float v);  // IEEE binary16, round to nearest even
  void varint(uint64_t v);  // LEB128, 1 byte per 7 bits
  // A model parameter in the blob's storage precision; f16 clamps to +-65504 (never Inf).
  void value(float v, Precision precision);
  void append(std::span<const uint8_t> bytes) { bytes_.insert(bytes_.end(), bytes.begin(), bytes.end()); }
  size_t size() const { return bytes_.size(); }
  const std::vector<uint8_t>& bytes() const { return bytes_; }
  std::vector<uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<uint8_t> bytes_;
};

// `v` as value() stores it and ByteReader::value() reads it back.
float stored_value(float v, Precision precision);

// The encoded size of varint(v).
size_t varint_size(uint64_t v);

class ByteReader {
 public:
  // `what` names the region in error messages ("payload", "config").
  ByteReader(std::span<const uint8_t> bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}

  uint8_t u8();
  uint16_t u16();
  uint32_t u32();
  float f32();
  float f16();
  uint64_t varint();
  float value(Precision precision);
  std::span<const uint8_t> take(size_t n);

  size_t remaining() const { return bytes_.size() - pos_; }
  size_t position() const { return pos_; }
  // True when at least count * unit bytes remain (overflow-safe); otherwise sets the error.
  bool remaining_at_least(uint64_t count, size_t unit, const char* field);
  // Marks the reader failed with a message about `field`, e.g. a value out of range.
  void fail(const std::string& message);
  bool ok() const { return status_.ok(); }
  // True when the first error was a read past the end (rather than a bad value).
  bool truncated() const { return truncated_; }
  // The first error, or, when `must_be_empty`, an error for unread trailing bytes.
  Status finish(bool must_be_empty = true) const;
  const Status& status() const { return status_; }

 private:
  bool need(size_t n);
  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
  std::string what_;
  Status status_;
  bool truncated_ = false;
};

}  // namespace sphc::format
