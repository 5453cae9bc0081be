#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "format/range_coder.h"

using namespace sphc::format;

TEST_CASE("range coder round-trips adaptive bits and direct bits", "[format][range]") {
  std::mt19937 rng(7);
  std::vector<int> bits;
  std::vector<uint32_t> direct;
  RangeEncoder e;
  uint16_t p[4] = {kProbabilityHalf, kProbabilityHalf, kProbabilityHalf, kProbabilityHalf};
  for (int i = 0; i < 20000; ++i) {
    const int ctx = i % 4;
    const int bit = (rng() % 100) < static_cast<unsigned>(5 + 30 * ctx);  // skewed per context
    bits.push_back(bit);
    e.encode_bit(p[ctx], bit);
    if (i % 97 == 0) {
      direct.push_back(rng() & 0xFFFFu);
      e.encode_direct(direct.back(), 16);
    }
  }
  const auto bytes = e.finish();
  RangeDecoder d(bytes);
  uint16_t q[4] = {kProbabilityHalf, kProbabilityHalf, kProbabilityHalf, kProbabilityHalf};
  size_t k = 0;
  for (int i = 0; i < 20000; ++i) {
    REQUIRE(d.decode_bit(q[i % 4]) == bits[static_cast<size_t>(i)]);
    if (i % 97 == 0) REQUIRE(d.decode_direct(16) == direct[k++]);
  }
  // Skewed bits compress: entropy of the four contexts is well under one bit per symbol.
  CHECK(bytes.size() < 20000 / 8 * 0.85 + direct.size() * 2);
}

TEMPLATE_TEST_CASE("integer model round-trips every magnitude class and adapts", "[format][range]", IntegerModel,
                   CountingIntegerModel) {
  std::vector<int32_t> values = {0, 1, -1, 2, -2, 3, 4, 7, 8, -9, 255, 256, -65535, 1 << 20, 2147483647, -2147483647};
  std::mt19937 rng(3);
  std::geometric_distribution<int> geo(0.6);
  for (int i = 0; i < 5000; ++i) values.push_back((rng() & 1 ? 1 : -1) * geo(rng));
  RangeEncoder e;
  TestType m;
  for (int32_t v : values) m.encode(e, v);
  const auto bytes = e.finish();
  RangeDecoder d(bytes);
  TestType n;
  for (int32_t v : values) REQUIRE(n.decode(d) == v);
  // Mostly small values: far below 32 bits each.
  CHECK(bytes.size() * 8 < values.size() * 3);
}

TEST_CASE("decoding garbage or truncated streams never crashes and stays bounded", "[format][range]") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> junk(static_cast<size_t>(rng() % 40));
    for (auto& b : junk) b = static_cast<uint8_t>(rng());
    RangeDecoder d(junk);
    IntegerModel m;
    for (int i = 0; i < 100; ++i) {
      const int32_t v = m.decode(d);
      CHECK(v >= -2147483647);
    }
  }
  RangeDecoder empty(std::span<const uint8_t>{});
  IntegerModel m;
  CHECK(m.decode(empty) == 0);
}

TEST_CASE("the same symbols give the same bytes", "[format][range]") {
  auto encode = [] {
    RangeEncoder e;
    IntegerModel m;
    for (int i = -300; i < 300; ++i) m.encode(e, i * i % 17 - 8);
    return e.finish();
  };
  CHECK(encode() == encode());
}

TEST_CASE("counting bits round-trip and learn a skewed source faster than fixed-rate bits", "[format][range]") {
  // 64 contexts, 24 bits each, 1 in 16 ones: what a small payload with many contexts sees.
  std::mt19937 rng(21);
  std::vector<int> bits(64 * 24);
  for (auto& b : bits) b = rng() % 16 == 0;
  auto encode = [&](auto fresh) {
    RangeEncoder e;
    std::vector<decltype(fresh)> contexts(64, fresh);
    for (size_t i = 0; i < bits.size(); ++i) e.encode_bit(contexts[i % 64], bits[i]);
    return e.finish();
  };
  const auto counting = encode(CountingBit{});
  const auto fixed = encode(kProbabilityHalf);
  RangeDecoder d(counting);
  std::vector<CountingBit> contexts(64);
  for (size_t i = 0; i < bits.size(); ++i) REQUIRE(d.decode_bit(contexts[i % 64]) == bits[i]);
  INFO("counting " << counting.size() << " B, fixed-rate " << fixed.size() << " B");
  CHECK(counting.size() < 0.8 * fixed.size());
  // The shift grows with the age of the context and stops at the fixed rate's.
  CountingBit c;
  CHECK(c.shift() == 1);
  for (int i = 0; i < 40; ++i) c.count_one();
  CHECK(c.shift() == kAdaptShift);
}

TEST_CASE("a stream ends in as few bytes as its symbols need", "[format][range]") {
  // k equiprobable bits need k / 8 bytes; the flush picks the value of the final interval with
  // the most trailing zeros, and the decoder reads zeros past the end.
  std::mt19937 rng(8);
  for (int k = 1; k <= 96; ++k) {
    std::vector<int> bits(static_cast<size_t>(k));
    for (auto& b : bits) b = static_cast<int>(rng() & 1);
    RangeEncoder e;
    for (int b : bits) e.encode_direct(static_cast<uint32_t>(b), 1);
    const auto bytes = e.finish();
    INFO(k << " bits in " << bytes.size() << " bytes");
    CHECK(bytes.size() <= static_cast<size_t>((k + 7) / 8 + 1));
    RangeDecoder d(bytes);
    for (int b : bits) REQUIRE(d.decode_direct(1) == static_cast<uint32_t>(b));
  }
}
