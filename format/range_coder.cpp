#include "format/range_coder.h"

#include <type_traits>

namespace sphc::format {
namespace {
constexpr uint32_t kTop = 1u << 24;
}  // namespace

void RangeEncoder::shift_low() {
  if (static_cast<uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const uint8_t carry = static_cast<uint8_t>(low_ >> 32);
    uint8_t byte = cache_;
    do {
      out_.push_back(static_cast<uint8_t>(byte + carry));
      byte = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<uint8_t>(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::encode_bit(uint16_t& probability, int bit) { encode_bit(probability, bit, kAdaptShift); }

void RangeEncoder::encode_bit(CountingBit& context, int bit) {
  encode_bit(context.probability, bit, context.shift());
  context.count_one();
}

void RangeEncoder::encode_bit(uint16_t& probability, int bit, int shift) {
  const uint32_t bound = (range_ >> kProbabilityBits) * probability;
  if (bit == 0) {
    range_ = bound;
    probability = static_cast<uint16_t>(probability + ((kProbabilityOne - probability) >> shift));
  } else {
    low_ += bound;
    range_ -= bound;
    probability = static_cast<uint16_t>(probability - (probability >> shift));
  }
  while (range_ < kTop) {
    range_ <<= 8;
    shift_low();
  }
}

void RangeEncoder::encode_direct(uint32_t value, int bits) {
  for (int i = bits - 1; i >= 0; --i) {
    range_ >>= 1;
    if ((value >> i) & 1u) low_ += range_;
    while (range_ < kTop) {
      range_ <<= 8;
      shift_low();
    }
  }
}

std::vector<uint8_t> RangeEncoder::finish() {
  // Any value in [low, low + range) decodes to the same symbols: take the one with the most
  // trailing zero bits, whose zero bytes are then dropped below (range >= 2^24 here, so at
  // least three of the four bytes of low go).
  for (int k = 32; k >= 0; --k) {
    const uint64_t mask = (uint64_t{1} << k) - 1;
    const uint64_t rounded = (low_ + mask) & ~mask;
    if (rounded - low_ < range_) {
      low_ = rounded;
      break;
    }
  }
  for (int i = 0; i < 5; ++i) shift_low();
  // The first byte is always the initial zero cache; the decoder skips it implicitly.
  out_.erase(out_.begin());
  // Trailing zero bytes carry no information: the decoder reads zeros past the end.
  while (!out_.empty() && out_.back() == 0) out_.pop_back();
  return std::move(out_);
}

RangeDecoder::RangeDecoder(std::span<const uint8_t> bytes) : bytes_(bytes) {
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
}

uint8_t RangeDecoder::next_byte() {
  // Past the end the stream continues with the zero bytes the encoder dropped.
  return pos_ < bytes_.size() ? bytes_[pos_++] : 0;
}

int RangeDecoder::decode_bit(uint16_t& probability) { return decode_bit(probability, kAdaptShift); }

int RangeDecoder::decode_bit(CountingBit& context) {
  const int bit = decode_bit(context.probability, context.shift());
  context.count_one();
  return bit;
}

int RangeDecoder::decode_bit(uint16_t& probability, int shift) {
  const uint32_t bound = (range_ >> kProbabilityBits) * probability;
  int bit;
  if (code_ < bound) {
    range_ = bound;
    probability = static_cast<uint16_t>(probability + ((kProbabilityOne - probability) >> shift));
    bit = 0;
  } else {
    code_ -= bound;
    range_ -= bound;
    probability = static_cast<uint16_t>(probability - (probability >> shift));
    bit = 1;
  }
  while (range_ < kTop) {
    range_ <<= 8;
    code_ = (code_ << 8) | next_byte();
  }
  return bit;
}

uint32_t RangeDecoder::decode_direct(int bits) {
  uint32_t value = 0;
  for (int i = 0; i < bits; ++i) {
    range_ >>= 1;
    uint32_t bit = 0;
    if (code_ >= range_) {
      code_ -= range_;
      bit = 1;
    }
    value = (value << 1) | bit;
    while (range_ < kTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
  }
  return value;
}

template <class Bit>
void BasicIntegerModel<Bit>::reset() {
  const Bit fresh = [] {
    if constexpr (std::is_same_v<Bit, uint16_t>) return kProbabilityHalf;
    else return Bit{};
  }();
  zero_ = sign_ = fresh;
  length_.fill(fresh);
  for (auto& m : mantissa_) m.fill(fresh);
}

template <class Bit>
void BasicIntegerModel<Bit>::encode(RangeEncoder& e, int32_t v) {
  e.encode_bit(zero_, v != 0);
  if (v == 0) return;
  e.encode_bit(sign_, v < 0);
  const uint32_t magnitude = v < 0 ? 0u - static_cast<uint32_t>(v) : static_cast<uint32_t>(v);
  int k = 0;
  while (k < kMaxBits && (magnitude >> (k + 1)) != 0) ++k;  // k = floor(log2 magnitude)
  for (int i = 0; i < k; ++i) e.encode_bit(length_[i], 1);
  if (k < kMaxBits) e.encode_bit(length_[k], 0);
  // Below the leading one: the top two bits adaptively (a bit tree), the rest directly.
  int node = 0;
  for (int i = k - 1; i >= 0 && i >= k - 2; --i) {
    const int bit = (magnitude >> i) & 1u;
    e.encode_bit(mantissa_[k][node], bit);
    node = node * 2 + 1 + bit;
  }
  if (k > 2) e.encode_direct(magnitude & ((1u << (k - 2)) - 1u), k - 2);
}

template <class Bit>
int32_t BasicIntegerModel<Bit>::decode(RangeDecoder& d) {
  if (!d.decode_bit(zero_)) return 0;
  const bool negative = d.decode_bit(sign_);
  int k = 0;
  while (k < kMaxBits && d.decode_bit(length_[k])) ++k;
  uint32_t magnitude = 1;
  int node = 0;
  for (int i = k - 1; i >= 0 && i >= k - 2; --i) {
    const int bit = d.decode_bit(mantissa_[k][node]);
    magnitude = (magnitude << 1) | static_cast<uint32_t>(bit);
    node = node * 2 + 1 + bit;
  }
  if (k > 2) magnitude = (magnitude << (k - 2)) | d.decode_direct(k - 2);
  // |v| <= 2^31 - 1 on the encoder side; a hostile stream may say 2^31: clamp, never overflow.
  const int32_t value = static_cast<int32_t>(magnitude & 0x7FFFFFFFu);
  return negative ? -value : value;
}

template class BasicIntegerModel<uint16_t>;
template class BasicIntegerModel<CountingBit>;

}  // namespace sphc::format
