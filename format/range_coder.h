// An adaptive binary range coder (the LZMA design with 15-bit probabilities: shift-5 adaptation,
// carry propagation through a cache byte; 15 rather than LZMA's 11 bits so that a near-certain
// bit, e.g. an all-zero wavelet subband, costs about 0.0014 bits instead of 0.02) and an adaptive integer code on top of it, for
// quantized payloads. Deterministic integer arithmetic only: the same symbols give the same
// bytes on every platform.
//
// Integers: v = 0 is one adaptive bit; otherwise a sign bit, the bit length k of |v| in unary
// with one adaptive context per position (an Elias-gamma prefix that learns the distribution
// of magnitudes), then the k - 1 bits below the leading one, the top two with adaptive
// contexts per k and the rest at probability 1/2. Each IntegerModel adapts separately, so
// differently distributed streams (e.g. per subband or per band) get their own.
//
// The decoder never reads past its input: past the end it sees zero bytes, and the caller
// bounds every count by what the blob can justify, so a hostile stream decodes to garbage
// values of bounded size, never to a crash or an unbounded allocation.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <span>
#include <vector>

namespace sphc::format {

inline constexpr int kProbabilityBits = 15;
inline constexpr uint16_t kProbabilityOne = 1u << kProbabilityBits;
inline constexpr uint16_t kProbabilityHalf = kProbabilityOne / 2;
inline constexpr int kAdaptShift = 5;  // a uint16_t context moves 1/32 of the way per bit

// A bit context that adapts by its age: the n-th bit it codes moves the probability about
// 1/(n + 1) of the way (shift bit_width(n)), as a count of the bits seen would, until the
// shift reaches kAdaptShift. A young context thus learns in a few bits what a fixed-rate one
// learns in dozens, which is what small payloads with many contexts need.
struct CountingBit {
  uint16_t probability = kProbabilityHalf;
  uint8_t seen = 0;
  int shift() const { return std::min(kAdaptShift, static_cast<int>(std::bit_width(static_cast<unsigned>(seen) + 1))); }
  void count_one() {
    if (seen < 255) ++seen;
  }
};

class RangeEncoder {
 public:
  void encode_bit(uint16_t& probability, int bit);
  void encode_bit(CountingBit& context, int bit);
  void encode_bit(uint16_t& probability, int bit, int shift);
  void encode_direct(uint32_t value, int bits);  // probability 1/2 each, most significant first
  std::vector<uint8_t> finish();

 private:
  void shift_low();
  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;
  std::vector<uint8_t> out_;
};

class RangeDecoder {
 public:
  explicit RangeDecoder(std::span<const uint8_t> bytes);
  int decode_bit(uint16_t& probability);
  int decode_bit(CountingBit& context);
  int decode_bit(uint16_t& probability, int shift);
  uint32_t decode_direct(int bits);

 private:
  uint8_t next_byte();
  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
  uint32_t range_ = 0xFFFFFFFFu, code_ = 0;
};

// Adaptive contexts of the integer code; magnitudes up to 2^31. Bit: uint16_t (fixed-rate
// contexts) or CountingBit.
template <class Bit>
class BasicIntegerModel {
 public:
  BasicIntegerModel() { reset(); }
  void reset();
  void encode(RangeEncoder& e, int32_t v);
  int32_t decode(RangeDecoder& d);

 private:
  static constexpr int kMaxBits = 31;
  Bit zero_;
  Bit sign_;
  std::array<Bit, kMaxBits + 1> length_;
  std::array<std::array<Bit, 3>, kMaxBits + 1> mantissa_;  // top two bits: a 3-node tree
};
using IntegerModel = BasicIntegerModel<uint16_t>;
using CountingIntegerModel = BasicIntegerModel<CountingBit>;

// The two directions of one coding walk: a walk written once as a template over Io calls
// bit(context, b) and integer(model, v) with the encoder's values; RangeEncoding codes them and
// returns them, RangeDecoding ignores them and returns what the stream holds, with integers
// clamped to [lo, hi] so that a hostile stream only decodes to other in-range values.
struct RangeEncoding {
  static constexpr bool kEncoding = true;
  template <class Context>
  int bit(Context& p, int b) {
    encoder.encode_bit(p, b);
    return b;
  }
  template <class Model>
  int32_t integer(Model& m, int32_t v) {
    m.encode(encoder, v);
    return v;
  }
  RangeEncoder encoder;
};

struct RangeDecoding {
  static constexpr bool kEncoding = false;
  RangeDecoding(std::span<const uint8_t> bytes, int32_t min, int32_t max) : decoder(bytes), lo(min), hi(max) {}
  template <class Context>
  int bit(Context& p, int) {
    return decoder.decode_bit(p);
  }
  template <class Model>
  int32_t integer(Model& m, int32_t) {
    return std::clamp(m.decode(decoder), lo, hi);
  }
  RangeDecoder decoder;
  int32_t lo, hi;
};

}  // namespace sphc::format
