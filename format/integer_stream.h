// Range-coded streams of quantized integers for the quantized payloads (Precision::kQuantized)
// of families whose parameters are a fixed list (polynomial coefficients, lobe parameters,
// grid texel residuals): value i is coded with the adaptive IntegerModel of its context
// contexts[i], so that differently distributed groups (bands, channels, parameter kinds) adapt
// separately. The count and the contexts come from the caller (the blob's config), never from
// the stream, so a hostile stream can only decode to other values: each clamped to
// +-max_magnitude.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace sphc::format {

std::vector<uint8_t> encode_integer_stream(std::span<const int32_t> values, std::span<const uint16_t> contexts,
                                           int context_count);

std::vector<int32_t> decode_integer_stream(std::span<const uint8_t> bytes, std::span<const uint16_t> contexts,
                                           int context_count, int32_t max_magnitude);

}  // namespace sphc::format
