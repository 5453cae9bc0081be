// Every model kind stored in a blob, with its pinned numeric value and its name.
// Values are part of the format (SPEC.md): never renumber, only append.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace sphc::format {

enum class ModelKind : uint8_t {
  kCube = 1,
  kPolar = 2,
  kPolarEqualArea = 3,
  kHemi = 4,
  kOcta = 5,
  kTetra = 6,
  kIcosa = 7,
  kHealpix = 8,
  kIsocube = 9,
  kSphericalHarmonics = 20,
  kHemisphericalHarmonics = 21,
  kHBasis = 22,
  kZernike = 23,
  kMakhotkin = 24,
  kSrbf = 40,
  kMixture = 41,
  kHaarWavelet = 60,
  kLinearWavelet = 61,
  kWavelet2d = 62,
};

// The model name used in spec strings and by `sphc info`, e.g. "cube", "polar-ea".
std::string_view to_string(ModelKind kind);
std::optional<ModelKind> model_kind_from_string(std::string_view name);
// True for values this build knows; a blob with another value is refused by name.
bool is_known_model_kind(uint8_t value);

// How the model stores its floating-point parameters. kQuantized ("q", format version 2):
// the family quantizes its parameters and range-codes the integers (each family's section of
// SPEC.md); the few scalars it stores outside that stream are f16, as with kF16.
enum class Precision : uint8_t { kF32 = 0, kF16 = 1, kQuantized = 2 };
std::string_view to_string(Precision p);
std::optional<Precision> precision_from_string(std::string_view s);
inline size_t bytes_per_value(Precision p) { return p == Precision::kF32 ? 4 : 2; }
// The oldest format version that can hold a blob of this precision (written by encoders, so
// blobs that need nothing new stay readable by older decoders).
inline uint8_t format_version_for(Precision p) { return p == Precision::kQuantized ? 2 : 1; }

}  // namespace sphc::format
