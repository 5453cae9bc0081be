// The two mixture families behind the Model interface (survey Sec. 5):
//   srbf:kernel=K,centers=golden|hammersley[,lobes=N][,nonneg=0|1]
//       fixed centres and one fixed width derived from (n, centers, kernel, domain)
//       (Sec. 5.3); the payload holds the amplitudes and the offset only.
//   mix:kernel=K,fit=F[,lobes=N][,nonneg=0|1]
//       every lobe parameter fitted; F in lsq, ceres, ceres-interleaved, em, reduce-em, west-em.
// Without lobes=N the lobe count is the largest whose blob fits the budget.
//
// Payload (values f32 or f16 by the context's precision, little endian):
//   mix   per lobe: theta, phi, [psi], u1, [u2] (anisotropic kernels in brackets),
//         then `channels` amplitudes; then `channels` offsets.
//   srbf  per lobe `channels` amplitudes; then `channels` offsets.
// Every fitter ends the same way: the geometry is rounded to the storage precision and the
// amplitudes are solved by least squares for that rounded geometry on the fine sample set,
// so that the decoded model is the one the amplitudes were fitted for.
// Quantized storage (precision q, mixture_quantized.cpp, quantized_payload.h): the same, with
// the geometry quantized to integers and the amplitudes quantized after their least squares;
// an encoder-side search over lobe counts and geometry precisions picks the lowest error
// within the budget.
#pragma once

#include <memory>
#include <string>

#include "mixture/mixture.h"
#include "mixture/quantized_payload.h"
#include "mixture/samples.h"
#include "mixture/seeding.h"
#include "model/model.h"

namespace sphc::mixture {

enum class Fitter : uint8_t { kLsq = 0, kCeres = 1, kCeresInterleaved = 2, kEm = 3, kReduceEm = 4, kWestEm = 5 };
std::string_view to_string(Fitter f);
std::vector<std::string> fitter_names();
std::optional<Fitter> fitter_from_string(std::string_view s);

struct MixtureConfig {
  bool fixed_centers = false;  // srbf
  KernelType kernel = KernelType::kVmf;
  int lobes = 16;
  Fitter fitter = Fitter::kReduceEm;  // mix
  Centers centers = Centers::kGolden;  // srbf
  bool nonneg = false;
  // Not stored: lobes came from the budget, so a quantized fit may choose fewer.
  bool lobes_from_budget = false;
};

inline constexpr int kMaxMixLobes = 512;
inline constexpr int kMaxSrbfLobes = 2048;

class MixtureModel final : public Model {
 public:
  MixtureModel(ModelContext context, MixtureConfig config);

  ModelKind kind() const override { return config_.fixed_centers ? ModelKind::kSrbf : ModelKind::kMixture; }
  std::string spec() const override;
  Status fit(const Target& target, const FitOptions& options, FitSummary* summary) override;
  void eval(const Vec3& d, float* out) const override;
  void write_config(format::ByteWriter& w) const override;
  void write_payload(format::ByteWriter& w) const override;
  Status read_payload(format::ByteReader& r) override;
  nlohmann::json describe() const override;
  size_t stored_value_count() const override;

  const MixtureConfig& config() const { return config_; }
  const Mixture& mixture() const { return mixture_; }
  Mixture& mixture() { return mixture_; }
  // Values per lobe in the payload.
  size_t values_per_lobe() const;

 private:
  bool quantized() const { return context().precision == Precision::kQuantized; }
  QuantizedLayout quantized_layout() const;
  // Quantizes one of `geometries` (fitted lobes, possibly of different counts; srbf: ignored,
  // the centres follow the lobe count) and the amplitudes solved for it, choosing the
  // configuration of lowest error on `fine` within the budget (mixture_quantized.cpp).
  Status fit_quantized(const FitSamples& fine, const std::vector<std::vector<Lobe>>& geometries,
                       const FitOptions& options, FitSummary& summary);
  Status read_quantized(format::ByteReader& r);

  MixtureConfig config_;
  Mixture mixture_;
  std::vector<uint8_t> coded_;  // quantized payload bytes (precision q, after a fit or a read)
};

// Reads a config written by write_config (srbf or mix).
Result<std::unique_ptr<Model>> decode_mixture_config(format::ByteReader& config, const ModelContext& context,
                                                     bool fixed_centers);

}  // namespace sphc::mixture
