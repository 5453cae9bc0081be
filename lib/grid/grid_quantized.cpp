// The quantized payload of every grid model (precision q; format/SPEC.md, "Grid models,
// precision q"): closed-loop DPCM of the support values in storage order.
//
// RGB is first turned into the orthonormal opponent colours of core/colour.h. Each value is
// predicted by the reconstructed previous value of its channel in storage order (grids store
// rows of neighbouring texels, so the previous one is usually a neighbour); the residual is
// quantized with one step and range-coded with an IntegerModel chosen by colour class and
// the magnitude of the previous residual of that channel. Closed loop: the encoder predicts
// from what the decoder will reconstruct, so errors never accumulate along a row. The
// encoder bisects on the step code for the finest step whose blob fits the budget.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

#include "core/colour.h"
#include "format/blob.h"
#include "format/quantizer.h"
#include "format/range_coder.h"
#include "grid/grid_model.h"

namespace sphc {
namespace {

constexpr int kBuckets = 5;
int bucket(int32_t q) {
  const int32_t m = std::abs(q);
  return m == 0 ? 0 : m == 1 ? 1 : m == 2 ? 2 : m <= 4 ? 3 : 4;
}

// A decoder may see at most this many values per payload byte (plus a small constant): a
// hostile config cannot make it allocate beyond what the blob's size justifies. Encoders stay
// far below (about 1.3 values per byte at kQuantizedHeadroom).
constexpr size_t kMaxValuesPerPayloadByte = 16;
constexpr size_t kMaxValuesFloor = 4096;

struct Dpcm {
  std::array<std::array<format::IntegerModel, kBuckets>, 2> models;
  std::array<double, 4> previous{};     // reconstructed previous value per channel
  std::array<int32_t, 4> previous_q{};  // its quantized residual
};

int colour_class(int channel, bool opponent) { return opponent && channel > 0 ? 1 : 0; }

}  // namespace

Status GridModel::quantize_to_budget(FitSummary* summary) {
  const int c = channels();
  const bool opponent = c == 3;
  const size_t count = support_count();
  std::vector<double> x(count * c);
  double largest = 1e-30;
  for (size_t i = 0; i < count; ++i) {
    const float* v = &values_[i * c];
    if (opponent) rgb_to_opponent(v[0], v[1], v[2], &x[i * 3]);
    else for (int ch = 0; ch < c; ++ch) x[i * c + ch] = v[ch];
    for (int ch = 0; ch < c; ++ch) largest = std::max(largest, std::fabs(x[i * c + ch]));
  }
  format::ByteWriter config;
  write_config(config);
  std::vector<double> reconstructed(x.size());
  auto code_at = [&](uint16_t code) {
    const double step = format::step_from_code(code);
    Dpcm dpcm;
    format::RangeEncoder e;
    for (size_t i = 0; i < count; ++i) {
      for (int ch = 0; ch < c; ++ch) {
        const int32_t q = format::quantize(x[i * c + ch] - dpcm.previous[ch], step);
        dpcm.models[colour_class(ch, opponent)][bucket(dpcm.previous_q[ch])].encode(e, q);
        dpcm.previous[ch] += q * step;
        dpcm.previous_q[ch] = q;
        reconstructed[i * c + ch] = dpcm.previous[ch];
      }
    }
    coded_ = e.finish();
    return format::blob_size(config.size(), 2 + coded_.size());
  };
  // Residuals of a step at least 2 |largest| / 2^23 cannot clamp; the coarsest useful step
  // quantizes every value to its predecessor.
  const uint16_t finest = static_cast<uint16_t>(std::min(65535, format::code_at_most(4 * largest / (1 << 23)) + 1));
  const uint16_t coarsest = std::max(finest, format::code_at_most(2 * largest / (1 - format::kDeadZoneRounding)));
  uint16_t code = coarsest;
  if (context().budget == 0) {
    code = static_cast<uint16_t>(std::max(static_cast<int>(finest), static_cast<int>(coarsest) - 12 * 256));
  } else {
    const auto fitting = format::finest_code_within(finest, coarsest, context().budget, code_at);
    if (!fitting) {
      return Status::Invalid(spec() + ": the budget of " + std::to_string(context().budget) +
                             " bytes does not hold even the coarsest quantized payload");
    }
    code = *fitting;
  }
  code_at(code);
  step_code_ = code;
  for (size_t i = 0; i < count; ++i) {
    float* v = &values_[i * c];
    if (opponent) {
      double rgb[3];
      opponent_to_rgb(reconstructed[i * 3], reconstructed[i * 3 + 1], reconstructed[i * 3 + 2], rgb);
      for (int ch = 0; ch < 3; ++ch) v[ch] = static_cast<float>(rgb[ch]);
    } else {
      for (int ch = 0; ch < c; ++ch) v[ch] = static_cast<float>(reconstructed[i * c + ch]);
    }
  }
  if (summary) summary->notes.push_back("quantized: DPCM step " + std::to_string(format::step_from_code(code)));
  return Status::Ok();
}

Status GridModel::read_quantized(format::ByteReader& r) {
  step_code_ = r.u16();
  if (!r.ok()) return r.status();
  const auto bytes = r.take(r.remaining());
  const int c = channels();
  const size_t count = support_count();
  if (count * c > kMaxValuesFloor + kMaxValuesPerPayloadByte * (bytes.size() + 2)) {
    return Status::Corrupt("quantized grid of " + std::to_string(count * c) + " values in a payload of " +
                           std::to_string(bytes.size() + 2) + " bytes (at most " +
                           std::to_string(kMaxValuesPerPayloadByte) + " values per byte)");
  }
  coded_.assign(bytes.begin(), bytes.end());
  allocate();
  const bool opponent = c == 3;
  const double step = format::step_from_code(step_code_);
  Dpcm dpcm;
  format::RangeDecoder d(coded_);
  for (size_t i = 0; i < count; ++i) {
    double x[4];
    for (int ch = 0; ch < c; ++ch) {
      const int32_t q = std::clamp(dpcm.models[colour_class(ch, opponent)][bucket(dpcm.previous_q[ch])].decode(d),
                                   -format::kMaxQuantized, format::kMaxQuantized);
      dpcm.previous[ch] += q * step;
      dpcm.previous_q[ch] = q;
      x[ch] = dpcm.previous[ch];
    }
    float* v = &values_[i * c];
    if (opponent) {
      double rgb[3];
      opponent_to_rgb(x[0], x[1], x[2], rgb);
      for (int ch = 0; ch < 3; ++ch) v[ch] = static_cast<float>(rgb[ch]);
    } else {
      for (int ch = 0; ch < c; ++ch) v[ch] = static_cast<float>(x[ch]);
    }
    for (int ch = 0; ch < c; ++ch) {
      if (!std::isfinite(v[ch])) return Status::Corrupt("a quantized grid value is beyond float range");
    }
  }
  return Status::Ok();
}

}  // namespace sphc
