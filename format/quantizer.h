// The scalar quantizer of quantized payloads (Precision::kQuantized): a step size stored as a
// 16-bit code, and uniform quantization with a dead zone.
//
// Step code c (u16): step = (256 + (c & 255)) * 2^((c >> 8) - 136), i.e. 2^(e - 128) times a
// mantissa in [1, 2) with 8 fraction bits: every code is exact in double on every platform,
// codes are monotone in the step, and steps span 2^-128 to 2^128 in 0.4 % increments.
// Reconstruction is q * step (SPEC.md); the encoder's rounding offset (below 1/2: a dead zone
// around zero, which pays for Laplacian-like data) is an encoder choice the decoder never sees.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>

namespace sphc::format {

inline double step_from_code(uint16_t code) {
  return std::ldexp(256.0 + (code & 255u), static_cast<int>(code >> 8) - 136);
}
// The largest code whose step is <= step (0 when step is below the smallest step).
uint16_t code_at_most(double step);

inline constexpr double kDeadZoneRounding = 0.4;
// Quantizers clamp |q| to this, so q * step stays finite in float for any step a blob allows
// when the decoder also clamps (decode bounds).
inline constexpr int32_t kMaxQuantized = 1 << 24;

inline int32_t quantize(double x, double step, double rounding = kDeadZoneRounding) {
  const double m = std::floor(std::fabs(x) / step + rounding);
  const int32_t q = m >= kMaxQuantized ? kMaxQuantized : static_cast<int32_t>(m);
  return x < 0 ? -q : q;
}

// Rate control of every quantized payload: the finest step code in [finest, coarsest] whose
// blob (size_at(code) bytes) fits `budget`, assuming sizes shrink as the step grows. Gallops
// from the coarse end by octaves (256 codes), then bisects, so the costly fine steps are
// probed only near the answer. nullopt when even `coarsest` does not fit.
std::optional<uint16_t> finest_code_within(uint16_t finest, uint16_t coarsest, size_t budget,
                                           const std::function<size_t(uint16_t code)>& size_at);

}  // namespace sphc::format
