#include "mixture/quantized_payload.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

#include "core/colour.h"
#include "format/bytes.h"
#include "format/quantizer.h"
#include "format/range_coder.h"

namespace sphc::mixture {
namespace {

// Buckets of a neighbourhood magnitude (contexts of amplitudes).
constexpr int kBuckets = 7;
int bucket(int64_t m) { return m == 0 ? 0 : m == 1 ? 1 : m == 2 ? 2 : m <= 4 ? 3 : m <= 8 ? 4 : m <= 16 ? 5 : 6; }

// Context numbers of the stream.
enum : int { kU1Context = 0, kU2Context, kOffsetContext, kAmplitudeContexts };
constexpr int kContextCount = kAmplitudeContexts + 2 * kBuckets;

// Gaps between sorted centre codes: n codes spread over N, so the gaps are close to geometric
// with mean N / n, for which a Rice code with 2^r ~ ln 2 * N / n is within a few hundredths
// of a bit of the entropy: the quotient in unary with adaptive bits (one context per
// position, the last shared), the r low bits directly.
constexpr int kQuotientContexts = 16;
int rice_bits(uint64_t codes, int lobes) {
  int r = 0;
  while (r < 31 && (uint64_t{1} << (r + 1)) * static_cast<uint64_t>(std::max(lobes, 1)) * 100 <= 69 * codes) ++r;
  return r;
}

class GapCoder {
 public:
  explicit GapCoder(int rice) : rice_(rice) { quotient_.fill(format::kProbabilityHalf); }
  void encode(format::RangeEncoder& e, uint32_t gap) {
    const uint32_t q = gap >> rice_;
    for (uint32_t i = 0; i < q; ++i) e.encode_bit(quotient_[std::min<uint32_t>(i, kQuotientContexts - 1)], 1);
    e.encode_bit(quotient_[std::min<uint32_t>(q, kQuotientContexts - 1)], 0);
    if (rice_ > 0) e.encode_direct(gap & ((1u << rice_) - 1u), rice_);
  }
  // The next code after `previous`, or nothing when it would reach `codes` (corrupt): the
  // unary run is cut there, so a hostile stream costs at most codes / 2^r bits.
  std::optional<uint64_t> decode(format::RangeDecoder& d, uint64_t previous, uint64_t codes) {
    uint64_t q = 0;
    while (d.decode_bit(quotient_[std::min<uint64_t>(q, kQuotientContexts - 1)])) {
      ++q;
      if (previous + (q << rice_) >= codes) return std::nullopt;
    }
    const uint64_t code = previous + (q << rice_) + (rice_ > 0 ? d.decode_direct(rice_) : 0);
    if (code >= codes) return std::nullopt;
    return code;
  }

 private:
  int rice_;
  std::array<uint16_t, kQuotientContexts> quotient_;
};

const char* family_name(const QuantizedLayout& layout) { return layout.fixed_centers ? "srbf" : "mix"; }

// The two Fibonacci numbers F <= sqrt(n) < F' (1, 2 for n < 4): the index offsets of the
// nearest earlier centres on the Golden-ratio spiral (measured for n = 64, 300, 1000: the
// two nearest earlier centres are at these offsets or the next Fibonacci numbers for 60-80 %
// of the centres; the rest are near the poles, where the spiral's rings are short).
std::array<int, 2> spiral_neighbours(int n) {
  int a = 1, b = 2;
  while (static_cast<int64_t>(b) * b <= n) {
    const int next = a + b;
    a = b;
    b = next;
  }
  return {a, b};
}

// The context of amplitude (lobe, channel); `coded` holds every amplitude coded before it.
class AmplitudeContexts {
 public:
  explicit AmplitudeContexts(const QuantizedLayout& layout)
      : channels_(layout.channels),
        opponent_(layout.channels == 3),
        spiral_(layout.fixed_centers && layout.centers == Centers::kGolden),
        neighbours_(spiral_neighbours(layout.lobes)) {}

  int context(size_t lobe, int channel, const std::vector<int32_t>& coded) const {
    const int colour_class = opponent_ && channel > 0 ? 1 : 0;
    int64_t m = 0;
    if (spiral_) {
      for (int offset : neighbours_) {
        if (lobe >= static_cast<size_t>(offset)) m += std::abs(static_cast<int64_t>(coded[(lobe - offset) * channels_ + channel]));
      }
    } else if (colour_class == 1) {
      m = std::abs(static_cast<int64_t>(coded[lobe * channels_]));  // this lobe's luma
    }
    return kAmplitudeContexts + colour_class * kBuckets + bucket(m);
  }

 private:
  int channels_;
  bool opponent_, spiral_;
  std::array<int, 2> neighbours_;
};

int32_t clamp_decoded(int32_t v) { return std::clamp(v, -format::kMaxQuantized, format::kMaxQuantized); }

}  // namespace

size_t quantized_head_bytes(const QuantizedLayout& layout) {
  if (layout.fixed_centers) return 2;
  return is_anisotropic(layout.kernel) ? 5 : 4;
}

size_t min_payload_bytes(int lobes) {
  const size_t n = static_cast<size_t>(std::max(lobes, 0));
  return n <= kMaxLobesFloor ? 0 : (n - kMaxLobesFloor + kMaxLobesPerPayloadByte - 1) / kMaxLobesPerPayloadByte;
}

uint32_t encode_direction(const Vec3& d, int bits, Domain domain) {
  double a, b;
  if (domain == Domain::kHemisphere) {
    const double z = std::max(d.z, 0.0);
    const double l1 = std::abs(d.x) + std::abs(d.y) + z;
    const double x = l1 > 0 ? d.x / l1 : 0, y = l1 > 0 ? d.y / l1 : 0;
    a = x - y, b = x + y;
  } else {
    const double l1 = std::abs(d.x) + std::abs(d.y) + std::abs(d.z);
    const double x = l1 > 0 ? d.x / l1 : 0, y = l1 > 0 ? d.y / l1 : 0;
    if (d.z >= 0 || l1 == 0) {
      a = x, b = y;
    } else {
      a = (1 - std::abs(y)) * (x >= 0 ? 1.0 : -1.0);
      b = (1 - std::abs(x)) * (y >= 0 ? 1.0 : -1.0);
    }
  }
  const int half = (1 << (bits - 1)) - 1;
  const uint32_t levels = direction_levels(bits);
  auto index = [&](double v, int up) {
    const double f = std::clamp(v, -1.0, 1.0) * half;
    return static_cast<uint32_t>(std::clamp(static_cast<int>(std::floor(f)) + up, -half, half) + half);
  };
  // The nearest of the four codes around (a, b) in angle, not in (a, b).
  uint32_t best = 0;
  double best_dot = -2;
  for (int ua = 0; ua < 2; ++ua) {
    for (int ub = 0; ub < 2; ++ub) {
      const uint32_t code = index(a, ua) * levels + index(b, ub);
      const double c = dot(decode_direction(code, bits, domain), d);
      if (c > best_dot) best_dot = c, best = code;
    }
  }
  return best;
}

Vec3 decode_direction(uint32_t code, int bits, Domain domain) {
  const uint32_t levels = direction_levels(bits);
  const double half = (1 << (bits - 1)) - 1;
  const double a = (static_cast<double>(code / levels) - half) / half;
  const double b = (static_cast<double>(code % levels) - half) / half;
  if (domain == Domain::kHemisphere) {
    const double x = (a + b) / 2, y = (b - a) / 2;
    return normalize(Vec3(x, y, 1 - std::abs(x) - std::abs(y)));
  }
  const double z = 1 - std::abs(a) - std::abs(b);
  if (z >= 0) return normalize(Vec3(a, b, z));
  return normalize(Vec3((1 - std::abs(b)) * (a >= 0 ? 1.0 : -1.0), (1 - std::abs(a)) * (b >= 0 ? 1.0 : -1.0), z));
}

Lobe decode_lobe(const QuantizedMixture& q, size_t i, const QuantizedLayout& layout) {
  const Vec3 c = decode_direction(q.directions[i], q.direction_bits, layout.domain);
  const Spherical sc = to_spherical(c);
  Lobe lobe;
  lobe.theta = sc.theta;
  lobe.phi = sc.theta < 1e-12 || sc.theta > kPi - 1e-12 ? 0.0 : sc.phi;  // as lobe_from_axes
  const double unit = std::ldexp(1.0, -q.sharpness_shift);
  lobe.u1 = q.u1[i] * unit;
  if (is_anisotropic(layout.kernel)) {
    lobe.u2 = q.u2[i] * unit;
    lobe.psi = q.psi[i] * kPi / std::ldexp(1.0, q.angle_bits);
  }
  return lobe;
}

std::vector<uint8_t> encode_quantized(const QuantizedMixture& q, const QuantizedLayout& layout) {
  format::ByteWriter w;
  w.u16(q.step_code);
  const bool aniso = !layout.fixed_centers && is_anisotropic(layout.kernel);
  if (!layout.fixed_centers) {
    w.u8(q.direction_bits);
    w.u8(q.sharpness_shift);
    if (aniso) w.u8(q.angle_bits);
  }
  std::array<format::IntegerModel, kContextCount> models;
  format::RangeEncoder e;
  const AmplitudeContexts contexts(layout);
  const int ch = layout.channels;
  const uint32_t levels = direction_levels(q.direction_bits);
  GapCoder gaps(rice_bits(static_cast<uint64_t>(levels) * levels, layout.lobes));
  uint32_t previous = 0;
  for (size_t i = 0; i < static_cast<size_t>(layout.lobes); ++i) {
    if (!layout.fixed_centers) {
      gaps.encode(e, q.directions[i] - previous);
      previous = q.directions[i];
      models[kU1Context].encode(e, q.u1[i]);
      if (aniso) {
        models[kU2Context].encode(e, q.u2[i]);
        e.encode_direct(q.psi[i], q.angle_bits);
      }
    }
    for (int c = 0; c < ch; ++c) models[contexts.context(i, c, q.amplitudes)].encode(e, q.amplitudes[i * ch + c]);
  }
  for (int c = 0; c < ch; ++c) models[kOffsetContext].encode(e, q.offset[c]);
  w.append(e.finish());
  std::vector<uint8_t> bytes = w.bytes();
  bytes.resize(std::max(bytes.size(), min_payload_bytes(layout.lobes)), 0);
  return bytes;
}

Result<QuantizedMixture> decode_quantized(std::span<const uint8_t> payload, const QuantizedLayout& layout) {
  const std::string name = family_name(layout);
  if (static_cast<size_t>(layout.lobes) > kMaxLobesFloor + kMaxLobesPerPayloadByte * payload.size()) {
    return Status::Corrupt(name + ": " + std::to_string(layout.lobes) + " quantized lobes in a payload of " +
                           std::to_string(payload.size()) + " bytes (at most " + std::to_string(kMaxLobesFloor) +
                           " + " + std::to_string(kMaxLobesPerPayloadByte) + " per byte)");
  }
  const size_t head = quantized_head_bytes(layout);
  if (payload.size() < head) {
    return Status::Corrupt(name + " payload is truncated: needed " + std::to_string(head - payload.size()) +
                           " more bytes at offset " + std::to_string(payload.size()) + ", 0 left");
  }
  QuantizedMixture q;
  q.step_code = static_cast<uint16_t>(payload[0] | (payload[1] << 8));
  const bool aniso = !layout.fixed_centers && is_anisotropic(layout.kernel);
  if (!layout.fixed_centers) {
    q.direction_bits = payload[2];
    q.sharpness_shift = payload[3];
    q.angle_bits = aniso ? payload[4] : 0;
    if (q.direction_bits < kMinDirectionBits || q.direction_bits > kMaxDirectionBits) {
      return Status::Corrupt("mix: direction bits " + std::to_string(q.direction_bits) + " out of range [" +
                             std::to_string(kMinDirectionBits) + ", " + std::to_string(kMaxDirectionBits) + "]");
    }
    if (q.sharpness_shift > kMaxSharpnessShift) {
      return Status::Corrupt("mix: sharpness shift " + std::to_string(q.sharpness_shift) + " above " +
                             std::to_string(kMaxSharpnessShift));
    }
    if (q.angle_bits > kMaxAngleBits) {
      return Status::Corrupt("mix: angle bits " + std::to_string(q.angle_bits) + " above " + std::to_string(kMaxAngleBits));
    }
  }
  const size_t n = static_cast<size_t>(layout.lobes);
  const int ch = layout.channels;
  std::array<format::IntegerModel, kContextCount> models;
  format::RangeDecoder d(payload.subspan(head));
  const AmplitudeContexts contexts(layout);
  q.amplitudes.assign(n * ch, 0);
  if (!layout.fixed_centers) {
    q.directions.resize(n);
    q.u1.resize(n);
    if (aniso) q.u2.resize(n), q.psi.resize(n);
  }
  const uint32_t levels = direction_levels(q.direction_bits);
  const uint64_t codes = static_cast<uint64_t>(levels) * levels;
  GapCoder gaps(rice_bits(codes, layout.lobes));
  const double unit = std::ldexp(1.0, -q.sharpness_shift);
  uint64_t previous = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!layout.fixed_centers) {
      const auto code = gaps.decode(d, previous, codes);
      if (!code) {
        return Status::Corrupt("mix: lobe " + std::to_string(i) + " direction code beyond " + std::to_string(codes - 1));
      }
      q.directions[i] = static_cast<uint32_t>(*code);
      previous = *code;
      q.u1[i] = clamp_decoded(models[kU1Context].decode(d));
      if (aniso) {
        q.u2[i] = clamp_decoded(models[kU2Context].decode(d));
        q.psi[i] = d.decode_direct(q.angle_bits);
      }
      const double u1 = q.u1[i] * unit, u2 = aniso ? q.u2[i] * unit : 0.0;
      if (!(u1 >= kMinU && u1 <= kMaxU) || !(std::abs(u2) <= kMaxU)) {
        return Status::Corrupt("mix: lobe " + std::to_string(i) + " sharpness outside [" + std::to_string(kMinU) + ", " +
                               std::to_string(kMaxU) + "]");
      }
    }
    for (int c = 0; c < ch; ++c) {
      q.amplitudes[i * ch + c] = clamp_decoded(models[contexts.context(i, c, q.amplitudes)].decode(d));
    }
  }
  q.offset.resize(ch);
  for (int c = 0; c < ch; ++c) q.offset[c] = clamp_decoded(models[kOffsetContext].decode(d));
  return q;
}

Status dequantize(const QuantizedMixture& q, const QuantizedLayout& layout, const std::vector<Lobe>& fixed_geometry,
                  Mixture* out) {
  const size_t n = static_cast<size_t>(layout.lobes);
  const int ch = layout.channels;
  std::vector<Lobe> lobes;
  if (layout.fixed_centers) {
    lobes = fixed_geometry;
  } else {
    lobes.reserve(n);
    for (size_t i = 0; i < n; ++i) lobes.push_back(decode_lobe(q, i, layout));
  }
  const double step = format::step_from_code(q.step_code);
  // Values as the decoder holds them: opponent -> RGB in double, then the same doubles the
  // f32 path would hold (amplitudes are doubles in Mixture).
  auto to_values = [&](const int32_t* in, double* v) {
    double x[4];
    for (int c = 0; c < ch; ++c) x[c] = in[c] * step;
    if (ch == 3) opponent_to_rgb(x[0], x[1], x[2], v);
    else for (int c = 0; c < ch; ++c) v[c] = x[c];
  };
  std::vector<double> amplitudes(n * ch), offset(ch);
  for (size_t i = 0; i < n; ++i) to_values(&q.amplitudes[i * ch], &amplitudes[i * ch]);
  to_values(q.offset.data(), offset.data());
  auto beyond_float = [](double v) { return !(std::abs(v) <= 3.0e38); };
  if (std::any_of(amplitudes.begin(), amplitudes.end(), beyond_float) || std::any_of(offset.begin(), offset.end(), beyond_float)) {
    return Status::Corrupt(std::string(family_name(layout)) + ": a quantized amplitude is beyond float range");
  }
  out->set_lobes(std::move(lobes));
  out->amplitudes() = std::move(amplitudes);
  out->offset() = std::move(offset);
  return Status::Ok();
}

}  // namespace sphc::mixture
