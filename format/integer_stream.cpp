#include "format/integer_stream.h"

#include <algorithm>

#include "format/range_coder.h"

namespace sphc::format {

std::vector<uint8_t> encode_integer_stream(std::span<const int32_t> values, std::span<const uint16_t> contexts,
                                           int context_count) {
  std::vector<IntegerModel> models(static_cast<size_t>(std::max(1, context_count)));
  RangeEncoder e;
  for (size_t i = 0; i < values.size(); ++i) models[std::min<size_t>(contexts[i], models.size() - 1)].encode(e, values[i]);
  return e.finish();
}

std::vector<int32_t> decode_integer_stream(std::span<const uint8_t> bytes, std::span<const uint16_t> contexts,
                                           int context_count, int32_t max_magnitude) {
  std::vector<IntegerModel> models(static_cast<size_t>(std::max(1, context_count)));
  RangeDecoder d(bytes);
  std::vector<int32_t> out(contexts.size());
  for (size_t i = 0; i < out.size(); ++i) {
    out[i] = std::clamp(models[std::min<size_t>(contexts[i], models.size() - 1)].decode(d), -max_magnitude, max_magnitude);
  }
  return out;
}

}  // namespace sphc::format
