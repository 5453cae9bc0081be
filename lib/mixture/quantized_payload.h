// The quantized payload of the mixture families (precision q; format/SPEC.md, "srbf, mix:
// Precision 2 (q)"): the integers a blob stores, their range coding, and their values.
//
// Amplitudes and offsets are integers times one step (u16 step code, format/quantizer.h), in
// the opponent colours of core/colour.h for 3 channels. mix also stores its geometry:
//   - centres by the octahedral unit-vector code of Cigolle et al. 2014 ("A Survey of
//     Efficient Representations for Independent Unit Vectors"), `direction_bits` per axis
//     (signed-normalized, so 0 and +-1 are exact); on the hemisphere the upper half of the
//     octahedron unfolded onto the whole square (a, b) = (x - y, x + y), one bit less per
//     lobe for the same spacing. The lobes are stored sorted by their code (the order of a
//     mixture's terms carries no information), so the codes are coded as gaps: about
//     log2(n) bits per lobe less than the codes themselves.
//   - sharpness u (kernels.h; u is the log of the exponent for most kernels, so a uniform
//     step in u is a relative step in the exponent) as integers times 2^-sharpness_shift;
//   - anisotropic kernels: the frame angle psi in [0, pi) (every kernel is even in x and y,
//     so psi and psi + pi are the same lobe) in `angle_bits` bits, and u2 like u1.
// Contexts (adaptive IntegerModels) separate what is distributed differently: gaps, u1, u2,
// luma and chroma amplitudes, offsets. srbf amplitudes also see their neighbours: on the
// Golden-ratio spiral the nearest earlier centres of centre i are mostly i - F and i - F'
// with F <= sqrt(n) < F' consecutive Fibonacci numbers, so the context of an amplitude is the
// magnitude of those two already coded ones (index arithmetic only, no geometry: the decoder
// must find the same contexts on every platform).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/sphere.h"
#include "core/status.h"
#include "mixture/mixture.h"
#include "mixture/seeding.h"

namespace sphc::mixture {

// What the blob's header and config say about the payload.
struct QuantizedLayout {
  bool fixed_centers = false;  // srbf: amplitudes only
  KernelType kernel = KernelType::kVmf;
  int lobes = 0;
  int channels = 3;
  Domain domain = Domain::kSphere;
  Centers centers = Centers::kGolden;  // srbf
};

// Valid ranges of the geometry precision fields (decoders refuse others).
inline constexpr int kMinDirectionBits = 2, kMaxDirectionBits = 15;
inline constexpr int kMaxSharpnessShift = 12;
inline constexpr int kMaxAngleBits = 16;

// A decoder refuses a blob whose config claims more lobes than this for its payload bytes:
// a tiny blob cannot make it build and evaluate thousands of lobes. Encoders pad the coded
// stream with zero bytes (which decode to nothing new) when a near-empty payload would
// fall below the bound.
inline constexpr size_t kMaxLobesFloor = 16;
inline constexpr size_t kMaxLobesPerPayloadByte = 4;
size_t min_payload_bytes(int lobes);
// Bytes of the fixed fields before the range-coded stream.
size_t quantized_head_bytes(const QuantizedLayout& layout);

struct QuantizedMixture {
  uint16_t step_code = 0;
  uint8_t direction_bits = 12, sharpness_shift = 4, angle_bits = 8;  // mix only
  // mix, per lobe in storage order (codes ascending): octahedral code a * L + b with
  // L = 2^direction_bits - 1, the sharpness integers and the frame angle integer.
  std::vector<uint32_t> directions;
  std::vector<int32_t> u1, u2;
  std::vector<uint32_t> psi;
  std::vector<int32_t> amplitudes;  // lobes * channels, lobe-major (opponent for 3 channels)
  std::vector<int32_t> offset;      // channels
};

// Bytes of the payload (the fixed fields, then the range-coded stream), padded to
// min_payload_bytes.
std::vector<uint8_t> encode_quantized(const QuantizedMixture& q, const QuantizedLayout& layout);
// Parses a payload; refuses bad fields, codes out of range and lobe counts the payload cannot
// justify (kCorruptBlob, messages name the family).
Result<QuantizedMixture> decode_quantized(std::span<const uint8_t> payload, const QuantizedLayout& layout);

// The values the integers stand for: mix geometry from its codes (srbf: `fixed_geometry`),
// amplitudes and offsets in the input's colours. Refuses values beyond float range.
Status dequantize(const QuantizedMixture& q, const QuantizedLayout& layout, const std::vector<Lobe>& fixed_geometry,
                  Mixture* out);

// Octahedral code of a unit direction at `bits` per axis (the nearest of the four codes
// around it, Cigolle et al.'s precise encoding), and its decoded direction.
uint32_t encode_direction(const Vec3& d, int bits, Domain domain);
Vec3 decode_direction(uint32_t code, int bits, Domain domain);
inline uint32_t direction_levels(int bits) { return (1u << bits) - 1; }

// The mix lobe the decoder builds from a centre code, sharpness integers and angle integer.
Lobe decode_lobe(const QuantizedMixture& q, size_t i, const QuantizedLayout& layout);

}  // namespace sphc::mixture
