#include "mixture/mixture_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/half.h"
#include "mixture/ceres_fit.h"
#include "mixture/em.h"
#include "mixture/lsq.h"
#include "mixture/reduction.h"
#include "mixture/samples.h"

namespace sphc::mixture {
namespace {

constexpr std::array<std::string_view, 6> kFitterNames = {"lsq", "ceres", "ceres-interleaved", "em", "reduce-em", "west-em"};

// Sample-set sizes: the final least squares sees up to 6 * 128^2 cells, EM 6 * 64^2, Ceres
// 6 * 24^2 (its dense Jacobian grows with samples x parameters).
constexpr size_t kFineSamples = 6 * 128 * 128;
constexpr size_t kEmSamples = 6 * 64 * 64;
constexpr size_t kCeresSamples = 6 * 24 * 24;
constexpr size_t kPeakSamples = 256;
// The survey's step 1 of Sec. 5.6: 20 n samples for the reduction.
constexpr int kReductionFactor = 20;

}  // namespace

std::string_view to_string(Fitter f) { return kFitterNames[static_cast<size_t>(f)]; }

std::vector<std::string> fitter_names() { return {kFitterNames.begin(), kFitterNames.end()}; }

std::optional<Fitter> fitter_from_string(std::string_view s) {
  for (size_t i = 0; i < kFitterNames.size(); ++i) {
    if (kFitterNames[i] == s) return static_cast<Fitter>(i);
  }
  return std::nullopt;
}

MixtureModel::MixtureModel(ModelContext context, MixtureConfig config)
    : Model(context), config_(config), mixture_(config.kernel, context.channels) {}

std::string MixtureModel::spec() const {
  std::string s = config_.fixed_centers ? "srbf:kernel=" : "mix:kernel=";
  s += std::string(to_string(config_.kernel)) + ",lobes=" + std::to_string(config_.lobes);
  if (config_.fixed_centers) s += std::string(",centers=") + (config_.centers == Centers::kGolden ? "golden" : "hammersley");
  else s += ",fit=" + std::string(to_string(config_.fitter));
  s += std::string(",nonneg=") + (config_.nonneg ? "1" : "0");
  return s;
}

size_t MixtureModel::values_per_lobe() const {
  if (config_.fixed_centers) return static_cast<size_t>(channels());
  return 2 + static_cast<size_t>(is_anisotropic(config_.kernel) ? 3 : 1) + static_cast<size_t>(channels());
}

namespace {

float stored(double v, Precision p) {
  const float f = static_cast<float>(std::clamp(v, -3.0e38, 3.0e38));
  if (p == Precision::kF32) return f;
  return half_to_float(float_to_half(std::clamp(f, -65504.0f, 65504.0f)));
}

// The geometry the decoder will see.
std::vector<Lobe> rounded(const std::vector<Lobe>& lobes, Precision p) {
  std::vector<Lobe> out = lobes;
  for (Lobe& l : out) {
    l.theta = stored(l.theta, p), l.phi = stored(l.phi, p), l.psi = stored(l.psi, p);
    l.u1 = stored(l.u1, p), l.u2 = stored(l.u2, p);
  }
  return out;
}

}  // namespace

Status MixtureModel::fit(const Target& target, const FitOptions& options, FitSummary* summary) {
  FitSummary local;
  FitSummary& sum = summary != nullptr ? *summary : local;
  const KernelType k = config_.kernel;
  const int n = config_.lobes;
  // Quantized fits measure every candidate configuration on these samples, so they keep the
  // brightest pixels out of the cells (samples.h): a sun's error is seen, not averaged away.
  const FitSamples fine = samples_at_most(target, kFineSamples, quantized() ? kPeakSamples : 0);
  if (fine.size() == 0) return Status::BadImage("mixture fit: the target has no samples");
  std::vector<Lobe> lobes;
  sum.method = config_.fixed_centers ? "least squares (fixed centres)" : std::string(to_string(config_.fitter));
  auto em = [&](const FitSamples& samples, std::vector<Lobe>& start) {
    const std::vector<double> mass = em_masses(samples);
    EmOptions eo;
    eo.threads = options.threads;
    const EmResult r = run_em(k, start, samples, mass, eo);
    sum.iterations += r.iterations;
    sum.final_cost = -r.log_likelihood;
    sum.termination = r.converged ? "converged" : "max iterations";
    if (r.reseeded > 0) sum.notes.push_back("re-seeded " + std::to_string(r.reseeded) + " degenerate lobes");
  };
  // The configured fitter's geometry for `count` lobes.
  auto fit_geometry = [&](int count, std::vector<Lobe>& lobes) -> Status {
    if (config_.fixed_centers || config_.fitter == Fitter::kLsq) {
      lobes = fixed_center_lobes(k, count, config_.centers, context().domain);
      sum.termination = "solved";
    } else if (config_.fitter == Fitter::kEm) {
      const FitSamples samples = samples_at_most(target, kEmSamples);
      const std::vector<double> mass = em_masses(samples);
      lobes = random_lobes(k, count, samples, options.seed, &mass);
      em(samples, lobes);
    } else if (config_.fitter == Fitter::kReduceEm || config_.fitter == Fitter::kWestEm) {
      const FitSamples samples = samples_at_most(target, kEmSamples);
      const auto reduced = reduce_mixture(reduction_components(target, kReductionFactor * count), count,
                                          config_.fitter == Fitter::kReduceEm ? ReductionMethod::kRunnalls : ReductionMethod::kWest);
      lobes = lobes_from_gaussians(k, reduced, max_sharpness(k, samples.spacing()));
      if (lobes.size() < static_cast<size_t>(count)) {
        // Fewer positive samples than lobes (dark or tiny maps): the rest start on a Golden-ratio set.
        const auto extra = fixed_center_lobes(k, count - static_cast<int>(lobes.size()), Centers::kGolden, context().domain);
        lobes.insert(lobes.end(), extra.begin(), extra.end());
        sum.notes.push_back("reduction left " + std::to_string(reduced.size()) + " components");
      }
      em(samples, lobes);
    } else {
      const FitSamples samples = samples_at_most(target, kCeresSamples);
      mixture_.set_lobes(random_lobes(k, count, samples, options.seed));
      CeresFitOptions co;
      co.interleaved = config_.fitter == Fitter::kCeresInterleaved;
      co.nonneg = config_.nonneg;
      co.threads = options.threads;
      if (options.progress) co.progress_fraction = options.progress;
      SPHC_RETURN_IF_ERROR(fit_ceres(mixture_, samples, co, &sum));
      lobes = mixture_.lobes();
    }
    return Status::Ok();
  };
  SPHC_RETURN_IF_ERROR(fit_geometry(n, lobes));
  if (quantized()) {
    std::vector<std::vector<Lobe>> geometries = {std::move(lobes)};
    if (!config_.fixed_centers && config_.lobes_from_budget && context().budget != 0 && n >= 2) {
      // Also a fit of half the lobes: more EM lobes can fit the pixels worse, which dropping
      // lobes of the larger fit does not undo (docs/mixture.md, "Quantized storage").
      geometries.emplace_back();
      SPHC_RETURN_IF_ERROR(fit_geometry(n / 2, geometries.back()));
    }
    SPHC_RETURN_IF_ERROR(fit_quantized(fine, geometries, options, sum));
    if (options.progress) options.progress(1.0);
    return Status::Ok();
  }
  mixture_.set_lobes(config_.fixed_centers ? lobes : rounded(lobes, context().precision));
  SPHC_RETURN_IF_ERROR(fit_amplitudes(mixture_, fine, LsqOptions{config_.nonneg, true, options.threads}));
  for (double a : mixture_.amplitudes()) {
    if (!std::isfinite(a)) return Status::Numerical("mixture fit: non-finite amplitude");
  }
  for (double a : mixture_.offset()) {
    if (!std::isfinite(a)) return Status::Numerical("mixture fit: non-finite offset");
  }
  if (options.progress) options.progress(1.0);
  return Status::Ok();
}

void MixtureModel::eval(const Vec3& d, float* out) const { mixture_.eval(d, out); }

void MixtureModel::write_config(format::ByteWriter& w) const {
  w.u8(static_cast<uint8_t>(config_.kernel));
  w.varint(static_cast<uint64_t>(config_.lobes));
  w.u8(config_.fixed_centers ? static_cast<uint8_t>(config_.centers) : static_cast<uint8_t>(config_.fitter));
  w.u8(config_.nonneg ? 1 : 0);
}

void MixtureModel::write_payload(format::ByteWriter& w) const {
  if (quantized()) {
    if (!coded_.empty()) {
      w.append(coded_);
      return;
    }
    // Unfitted: the fixed fields and the padding every payload of this lobe count has, so
    // that budgets see a lower bound of the final size.
    const size_t head = quantized_head_bytes(quantized_layout());
    for (size_t i = 0; i < std::max(head, min_payload_bytes(config_.lobes)); ++i) w.u8(0);
    return;
  }
  const bool half = context().precision == Precision::kF16;
  auto put = [&](double v) {
    const float f = stored(v, context().precision);
    if (half) w.f16(f);
    else w.f32(f);
  };
  const int ch = channels();
  // An unfitted model writes zero lobes of the configured count, so that budgets see the
  // final size.
  const size_t n = static_cast<size_t>(config_.lobes);
  const bool fitted = mixture_.size() == n;
  for (size_t i = 0; i < n; ++i) {
    if (!config_.fixed_centers) {
      const Lobe l = fitted ? mixture_.lobes()[i] : Lobe{};
      put(l.theta), put(l.phi);
      if (is_anisotropic(config_.kernel)) put(l.psi);
      put(l.u1);
      if (is_anisotropic(config_.kernel)) put(l.u2);
    }
    for (int c = 0; c < ch; ++c) put(fitted ? mixture_.amplitude(i, c) : 0.0);
  }
  for (int c = 0; c < ch; ++c) put(mixture_.offset()[c]);
}

Status MixtureModel::read_payload(format::ByteReader& r) {
  if (quantized()) return read_quantized(r);
  const size_t unit = format::bytes_per_value(context().precision);
  const size_t n = static_cast<size_t>(config_.lobes);
  if (!r.remaining_at_least(n * values_per_lobe() + channels(), unit, "mixture lobes")) return r.status();
  bool finite = true;
  auto get = [&]() {
    const double v = r.value(context().precision);
    finite = finite && std::isfinite(v);
    return v;
  };
  const int ch = channels();
  std::vector<Lobe> lobes = config_.fixed_centers
                                ? fixed_center_lobes(config_.kernel, config_.lobes, config_.centers, context().domain)
                                : std::vector<Lobe>(n);
  std::vector<double> amplitudes(n * ch);
  for (size_t i = 0; i < n; ++i) {
    if (!config_.fixed_centers) {
      Lobe& l = lobes[i];
      l.theta = get(), l.phi = get();
      if (is_anisotropic(config_.kernel)) l.psi = get();
      l.u1 = get();
      if (is_anisotropic(config_.kernel)) l.u2 = get();
      if (!(l.u1 >= kMinU && l.u1 <= kMaxU) || !(std::abs(l.u2) <= kMaxU)) {
        return Status::Corrupt("mixture: lobe " + std::to_string(i) + " sharpness outside [" + std::to_string(kMinU) + ", " +
                               std::to_string(kMaxU) + "]");
      }
    }
    for (int c = 0; c < ch; ++c) amplitudes[i * ch + c] = get();
  }
  std::vector<double> offset(ch);
  for (int c = 0; c < ch; ++c) offset[c] = get();
  if (!r.ok()) return r.status();
  if (!finite) return Status::Corrupt("mixture: non-finite value in the payload");
  mixture_.set_lobes(std::move(lobes));
  mixture_.amplitudes() = std::move(amplitudes);
  mixture_.offset() = std::move(offset);
  return Status::Ok();
}

nlohmann::json MixtureModel::describe() const {
  nlohmann::json j;
  j["kernel"] = std::string(to_string(config_.kernel));
  j["lobes"] = config_.lobes;
  j["anisotropic"] = is_anisotropic(config_.kernel);
  if (config_.fixed_centers) j["centers"] = config_.centers == Centers::kGolden ? "golden" : "hammersley";
  else j["fit"] = std::string(to_string(config_.fitter));
  j["nonneg"] = config_.nonneg;
  j["values_per_lobe"] = values_per_lobe();
  return j;
}

size_t MixtureModel::stored_value_count() const {
  return static_cast<size_t>(config_.lobes) * values_per_lobe() + static_cast<size_t>(channels());
}

Result<std::unique_ptr<Model>> decode_mixture_config(format::ByteReader& config, const ModelContext& context,
                                                     bool fixed_centers) {
  const uint8_t kernel = config.u8();
  const uint64_t lobes = config.varint();
  const uint8_t method = config.u8();
  const uint8_t nonneg = config.u8();
  if (!config.ok()) return config.status();
  const char* name = fixed_centers ? "srbf" : "mix";
  if (kernel >= kKernelCount) return Status::Corrupt(std::string(name) + ": unknown kernel " + std::to_string(kernel));
  const uint64_t max_lobes = fixed_centers ? kMaxSrbfLobes : kMaxMixLobes;
  if (lobes < 1 || lobes > max_lobes) {
    return Status::Corrupt(std::string(name) + ": lobe count " + std::to_string(lobes) + " out of range [1, " +
                           std::to_string(max_lobes) + "]");
  }
  if (method >= (fixed_centers ? 2 : kFitterNames.size())) {
    return Status::Corrupt(std::string(name) + ": unknown " + (fixed_centers ? "centre set " : "fitter ") + std::to_string(method));
  }
  if (nonneg > 1) return Status::Corrupt(std::string(name) + ": nonneg flag " + std::to_string(nonneg) + " is not 0 or 1");
  MixtureConfig c;
  c.fixed_centers = fixed_centers;
  c.kernel = static_cast<KernelType>(kernel);
  if (fixed_centers && is_anisotropic(c.kernel)) return Status::Corrupt("srbf: anisotropic kernel in config");
  c.lobes = static_cast<int>(lobes);
  if (fixed_centers) c.centers = static_cast<Centers>(method);
  else c.fitter = static_cast<Fitter>(method);
  c.nonneg = nonneg == 1;
  return std::unique_ptr<Model>(std::make_unique<MixtureModel>(context, c));
}

}  // namespace sphc::mixture
