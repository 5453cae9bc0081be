#include "format/model_kind.h"

#include <array>
#include <utility>

namespace sphc::format {
namespace {

constexpr std::array<std::pair<ModelKind, std::string_view>, 19> kNames = {{
    {ModelKind::kCube, "cube"},
    {ModelKind::kPolar, "polar"},
    {ModelKind::kPolarEqualArea, "polar-ea"},
    {ModelKind::kHemi, "hemi"},
    {ModelKind::kOcta, "octa"},
    {ModelKind::kTetra, "tetra"},
    {ModelKind::kIcosa, "icosa"},
    {ModelKind::kHealpix, "healpix"},
    {ModelKind::kIsocube, "isocube"},
    {ModelKind::kSphericalHarmonics, "sh"},
    {ModelKind::kHemisphericalHarmonics, "hsh"},
    {ModelKind::kHBasis, "hbasis"},
    {ModelKind::kZernike, "zernike"},
    {ModelKind::kMakhotkin, "makhotkin"},
    {ModelKind::kSrbf, "srbf"},
    {ModelKind::kMixture, "mix"},
    {ModelKind::kHaarWavelet, "haar"},
    {ModelKind::kLinearWavelet, "wavelet-linear"},
    {ModelKind::kWavelet2d, "wavelet2d"},
}};

}  // namespace

std::string_view to_string(ModelKind kind) {
  for (const auto& [k, name] : kNames) {
    if (k == kind) return name;
  }
  return "unknown";
}

std::optional<ModelKind> model_kind_from_string(std::string_view name) {
  for (const auto& [k, n] : kNames) {
    if (n == name) return k;
  }
  return std::nullopt;
}

bool is_known_model_kind(uint8_t value) {
  for (const auto& entry : kNames) {
    if (static_cast<uint8_t>(entry.first) == value) return true;
  }
  return false;
}

std::string_view to_string(Precision p) {
  return p == Precision::kF32 ? "f32" : p == Precision::kF16 ? "f16" : "q";
}

std::optional<Precision> precision_from_string(std::string_view s) {
  if (s == "f32") return Precision::kF32;
  if (s == "f16") return Precision::kF16;
  if (s == "q") return Precision::kQuantized;
  return std::nullopt;
}

}  // namespace sphc::format
