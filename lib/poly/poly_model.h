// The polynomial-basis model shared by every family of survey Sec. 4 (sh, hsh, hbasis,
// zernike, makhotkin): coefficients of a Basis per channel, fitted to a target by projection
// or least squares, optionally windowed (Eq. 10), stored as f32 or f16.
//
// Keys common to all families:
//   bands=N              the band count (default: the largest whose blob fits the budget)
//   window=none|lanczos  Eq. 10 applied to the fitted coefficients (band l of n times
//                        sin(pi l / n) n / (pi l)); the stored coefficients are the windowed ones
//   fit=project|lsq      project: Eq. 9 by quadrature over the target's samples (orthonormal
//                        bases only); lsq: least squares over the samples (always available;
//                        the only choice for non-orthogonal bases)
//
// Config bytes (after the blob header): varint bands, u8 flags (bit 0: lanczos window,
// bit 1: fitted by lsq; other bits reserved, zero), u8 variant (family-specific: sh's
// hemisphere extension, makhotkin's ortho; 0 otherwise).
// Payload: size() * channels values, coefficient-major ([i][channel]), f32 or f16 little endian;
// quantized (precision q): u16 step code, then the range-coded integers (format/
// integer_stream.h), coefficient-major, opponent colours for RGB (core/colour.h), one step for
// all (the bases are orthonormal or nearly so), contexts by band and colour class.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "model/model.h"
#include "model/params.h"
#include "model/registry.h"
#include "poly/basis.h"

namespace sphc {

enum class PolyWindow : uint8_t { kNone = 0, kLanczos = 1 };
enum class PolyFit : uint8_t { kProject = 0, kLeastSquares = 1 };

struct PolySettings {
  ModelKind kind = ModelKind::kSphericalHarmonics;
  int bands = 1;
  PolyWindow window = PolyWindow::kNone;
  PolyFit fit = PolyFit::kProject;
  uint8_t variant = 0;
  std::string variant_spec;  // family keys for spec(), e.g. ",hemi=even" or ",ortho=1"
  std::string variant_name;  // for describe(), e.g. "even extension"
};

class PolyModel final : public Model {
 public:
  PolyModel(ModelContext context, PolySettings settings, std::unique_ptr<Basis> basis);

  ModelKind kind() const override { return settings_.kind; }
  std::string spec() const override;
  Status fit(const Target& target, const FitOptions& options, FitSummary* summary) override;
  void eval(const Vec3& d, float* out) const override;
  void eval_batch(std::span<const Vec3> dirs, float* out) const override;
  void write_config(format::ByteWriter& w) const override;
  void write_payload(format::ByteWriter& w) const override;
  Status read_payload(format::ByteReader& r) override;
  nlohmann::json describe() const override;

  const Basis& basis() const { return *basis_; }
  const PolySettings& settings() const { return settings_; }
  // [i * channels + channel], as stored (windowed, rounded to the precision). Empty before
  // fit() or read_payload().
  const std::vector<float>& coefficients() const { return coefficients_; }
  // Sets coefficients directly (rounded to the precision); size must be size() * channels.
  Status set_coefficients(const std::vector<double>& coefficients);

 private:
  PolySettings settings_;
  std::unique_ptr<Basis> basis_;
  // Quantized storage (format/SPEC.md, polynomial bases, precision q).
  bool opponent() const;
  std::vector<uint16_t> quantizer_contexts() const;
  Status quantize_to_budget(const std::vector<double>& coefficients);
  void dequantize();  // quantized_ and step_code_ -> coefficients_

  std::vector<float> coefficients_;
  std::string fit_method_;
  uint16_t step_code_ = 0;
  std::vector<int32_t> quantized_;
  std::vector<uint8_t> coded_;
};

// What a family tells the shared create/decode code.
struct PolyFamilyTraits {
  ModelKind kind;
  int max_bands;
};

// Reads bands, window and fit; `orthonormal` says whether fit=project is allowed (default then)
// or fit must be lsq. make(bands, fit, window) builds a model; without bands=N the budget
// chooses the largest band count.
Result<std::unique_ptr<Model>> create_poly_model(
    ModelParams& params, const ModelContext& context, const PolyFamilyTraits& traits, bool orthonormal,
    const std::function<std::unique_ptr<Model>(int bands, PolyFit fit, PolyWindow window)>& make);

// Reads the common config; make(bands, fit, window, variant) validates the variant for the
// context and builds the model.
Result<std::unique_ptr<Model>> decode_poly_model(
    format::ByteReader& config, const ModelContext& context, const PolyFamilyTraits& traits,
    const std::function<Result<std::unique_ptr<Model>>(int bands, PolyFit fit, PolyWindow window, uint8_t variant)>&
        make);

// ParamInfo of the common keys.
std::vector<ParamInfo> poly_params(bool orthonormal);

}  // namespace sphc
