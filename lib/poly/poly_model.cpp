#include "poly/poly_model.h"

#include <algorithm>
#include <cmath>

#include "core/colour.h"
#include "core/half.h"
#include "core/parallel.h"
#include "format/blob.h"
#include "format/integer_stream.h"
#include "format/model_kind.h"
#include "format/quantizer.h"
#include "poly/legendre.h"
#include "poly/projection.h"

namespace sphc {
namespace {

constexpr uint8_t kFlagLanczos = 1u << 0;
constexpr uint8_t kFlagLeastSquares = 1u << 1;
constexpr uint8_t kKnownFlags = kFlagLanczos | kFlagLeastSquares;
constexpr size_t kBatch = Basis::kMaxBatch;

const char* window_name(PolyWindow w) { return w == PolyWindow::kLanczos ? "lanczos" : "none"; }
const char* fit_name(PolyFit f) { return f == PolyFit::kLeastSquares ? "lsq" : "project"; }

// The value as it will be stored, so that eval() before and after a round trip agree.
float round_to_precision(double v, Precision precision) {
  return format::stored_value(static_cast<float>(v), precision);
}

// Quantized payload contexts: one per band (up to 31) and colour class (luma / chroma).
constexpr int kBandContexts = 32;

}  // namespace

PolyModel::PolyModel(ModelContext context, PolySettings settings, std::unique_ptr<Basis> basis)
    : Model(context), settings_(std::move(settings)), basis_(std::move(basis)) {}

std::string PolyModel::spec() const {
  return std::string(format::to_string(settings_.kind)) + ":bands=" + std::to_string(settings_.bands) +
         settings_.variant_spec + ",window=" + window_name(settings_.window) + ",fit=" + fit_name(settings_.fit);
}

Status PolyModel::set_coefficients(const std::vector<double>& coefficients) {
  const size_t expected = basis_->size() * channels();
  if (coefficients.size() != expected) {
    return Status::Invalid("coefficient count " + std::to_string(coefficients.size()) + " != " +
                           std::to_string(expected) + " (basis size times channels)");
  }
  coefficients_.resize(expected);
  for (size_t i = 0; i < expected; ++i) {
    if (!std::isfinite(coefficients[i])) return Status::Numerical(spec() + ": a fitted coefficient is not finite");
    coefficients_[i] = round_to_precision(coefficients[i], context().precision);
  }
  return Status::Ok();
}

Status PolyModel::fit(const Target& target, const FitOptions& options, FitSummary* summary) {
  if (target.channels() != channels()) return Status::Invalid("target has a different channel count than the model");
  if (target.size() == 0) return Status::Invalid("the target has no samples in the domain");
  if (settings_.fit == PolyFit::kProject && !basis_->orthonormal()) {
    return Status::Invalid(spec() + ": fit=project needs an orthonormal basis; use fit=lsq");
  }
  std::vector<double> c;
  if (settings_.fit == PolyFit::kProject) {
    c = project_onto_basis(*basis_, target, options.threads);
    fit_method_ = "projection (Eq. 9, quadrature over " + std::to_string(target.size()) +
                  " samples with solid-angle weights)";
  } else {
    auto solved = least_squares_onto_basis(*basis_, target, options.threads, summary);
    if (!solved.ok()) return solved.status().WithContext(spec());
    c = std::move(solved.value());
    fit_method_ = "least squares (normal equations of " + std::to_string(target.size()) +
                  " samples, solid-angle weights, LDLT)";
  }
  if (settings_.window == PolyWindow::kLanczos) {
    const int c_count = channels();
    for (size_t i = 0; i < basis_->size(); ++i) {
      const double w = lanczos_window(basis_->band(i), settings_.bands);
      for (int ch = 0; ch < c_count; ++ch) c[i * c_count + ch] *= w;
    }
  }
  if (context().precision == Precision::kQuantized) {
    SPHC_RETURN_IF_ERROR(quantize_to_budget(c));
    fit_method_ += ", quantized (step " + std::to_string(format::step_from_code(step_code_)) + ")";
  } else {
    SPHC_RETURN_IF_ERROR(set_coefficients(c));
  }
  if (summary) {
    summary->method = fit_method_;
    summary->termination = "closed form";
    summary->iterations = 1;
    if (settings_.window == PolyWindow::kLanczos) summary->notes.push_back("Lanczos window (Eq. 10) applied");
  }
  return Status::Ok();
}

void PolyModel::eval(const Vec3& d, float* out) const { eval_batch(std::span<const Vec3>(&d, 1), out); }

void PolyModel::eval_batch(std::span<const Vec3> dirs, float* out) const {
  const int c = channels();
  if (coefficients_.empty()) {
    std::fill(out, out + dirs.size() * c, 0.0f);
    return;
  }
  const size_t n = basis_->size();
  // Reused across calls: eval() is called per direction by renderers and metrics.
  thread_local std::vector<double> values;
  values.resize(std::max(values.size(), n * kBatch));
  double acc[4][kBatch];
  for (size_t b = 0; b < dirs.size(); b += kBatch) {
    const size_t count = std::min(kBatch, dirs.size() - b);
    basis_->eval(dirs.subspan(b, count), values.data(), kBatch);
    for (int ch = 0; ch < c; ++ch) std::fill(acc[ch], acc[ch] + count, 0.0);
    for (size_t i = 0; i < n; ++i) {
      const double* row = values.data() + i * kBatch;
      for (int ch = 0; ch < c; ++ch) {
        const double coefficient = coefficients_[i * c + ch];
        for (size_t k = 0; k < count; ++k) acc[ch][k] += coefficient * row[k];
      }
    }
    for (size_t k = 0; k < count; ++k) {
      for (int ch = 0; ch < c; ++ch) out[(b + k) * c + ch] = static_cast<float>(acc[ch][k]);
    }
  }
}

void PolyModel::write_config(format::ByteWriter& w) const {
  w.varint(static_cast<uint64_t>(settings_.bands));
  uint8_t flags = 0;
  if (settings_.window == PolyWindow::kLanczos) flags |= kFlagLanczos;
  if (settings_.fit == PolyFit::kLeastSquares) flags |= kFlagLeastSquares;
  w.u8(flags);
  w.u8(settings_.variant);
}

bool PolyModel::opponent() const { return channels() == 3; }

std::vector<uint16_t> PolyModel::quantizer_contexts() const {
  const int c = channels();
  std::vector<uint16_t> contexts(basis_->size() * c);
  for (size_t i = 0; i < basis_->size(); ++i) {
    const int band = std::min(kBandContexts - 1, basis_->band(i));
    for (int ch = 0; ch < c; ++ch) contexts[i * c + ch] = static_cast<uint16_t>((ch > 0 && opponent() ? kBandContexts : 0) + band);
  }
  return contexts;
}

void PolyModel::dequantize() {
  const double step = format::step_from_code(step_code_);
  const int c = channels();
  coefficients_.assign(quantized_.size(), 0.0f);
  for (size_t i = 0; i * c < quantized_.size(); ++i) {
    double v[4];
    for (int ch = 0; ch < c; ++ch) v[ch] = quantized_[i * c + ch] * step;
    if (opponent()) {
      double rgb[3];
      opponent_to_rgb(v[0], v[1], v[2], rgb);
      for (int ch = 0; ch < 3; ++ch) v[ch] = rgb[ch];
    }
    for (int ch = 0; ch < c; ++ch) coefficients_[i * c + ch] = static_cast<float>(v[ch]);
  }
}

Status PolyModel::quantize_to_budget(const std::vector<double>& c) {
  const int channel_count = channels();
  std::vector<double> x(c.size());
  double largest = 1e-30;
  for (size_t i = 0; i * channel_count < c.size(); ++i) {
    double* v = &x[i * channel_count];
    if (opponent()) rgb_to_opponent(c[i * 3], c[i * 3 + 1], c[i * 3 + 2], v);
    else for (int ch = 0; ch < channel_count; ++ch) v[ch] = c[i * channel_count + ch];
    for (int ch = 0; ch < channel_count; ++ch) {
      if (!std::isfinite(v[ch])) return Status::Numerical(spec() + ": a fitted coefficient is not finite");
      largest = std::max(largest, std::fabs(v[ch]));
    }
  }
  const std::vector<uint16_t> contexts = quantizer_contexts();
  format::ByteWriter config;
  write_config(config);
  auto code_at = [&](uint16_t code) {
    quantized_.resize(x.size());
    const double step = format::step_from_code(code);
    for (size_t i = 0; i < x.size(); ++i) quantized_[i] = format::quantize(x[i], step);
    coded_ = format::encode_integer_stream(quantized_, contexts, 2 * kBandContexts);
    return format::blob_size(config.size(), 2 + coded_.size());
  };
  // An orthonormal basis makes one step for every coefficient the equal-slope choice; the
  // dead zone then drops the high bands the budget cannot afford, and the zeros cost
  // fractions of a bit. The finest step that fits the budget.
  const uint16_t finest = static_cast<uint16_t>(std::min(65535, format::code_at_most(largest / (1 << 23)) + 1));
  const uint16_t coarsest = std::max(finest, format::code_at_most(largest / (1 - format::kDeadZoneRounding)));
  uint16_t code = coarsest;
  if (context().budget == 0) {
    code = static_cast<uint16_t>(std::max(static_cast<int>(finest), static_cast<int>(coarsest) - 16 * 256));
  } else {
    const auto fitting = format::finest_code_within(finest, coarsest, context().budget, code_at);
    if (!fitting) {
      return Status::Invalid(spec() + ": the budget of " + std::to_string(context().budget) +
                             " bytes does not hold even an empty quantized payload");
    }
    code = *fitting;
  }
  code_at(code);
  step_code_ = code;
  dequantize();
  return Status::Ok();
}

void PolyModel::write_payload(format::ByteWriter& w) const {
  if (context().precision == Precision::kQuantized) {
    w.u16(step_code_);
    w.append(coded_);
    return;
  }
  const bool half = context().precision == Precision::kF16;
  const size_t count = basis_->size() * channels();
  for (size_t i = 0; i < count; ++i) {
    const float v = coefficients_.empty() ? 0.0f : coefficients_[i];
    if (half) w.f16(v);
    else w.f32(v);
  }
}

Status PolyModel::read_payload(format::ByteReader& r) {
  const size_t count = basis_->size() * channels();
  if (context().precision == Precision::kQuantized) {
    step_code_ = r.u16();
    if (!r.ok()) return r.status();
    const auto bytes = r.take(r.remaining());
    coded_.assign(bytes.begin(), bytes.end());
    quantized_ = format::decode_integer_stream(coded_, quantizer_contexts(), 2 * kBandContexts, format::kMaxQuantized);
    dequantize();
    for (float v : coefficients_) {
      if (!std::isfinite(v)) return Status::Corrupt("a polynomial coefficient is beyond float range");
    }
    fit_method_.clear();
    return Status::Ok();
  }
  if (!r.remaining_at_least(count, format::bytes_per_value(context().precision), "polynomial coefficients")) {
    return r.status();
  }
  coefficients_.assign(count, 0.0f);
  for (float& v : coefficients_) {
    v = r.value(context().precision);
    if (!std::isfinite(v)) {
      r.fail("a polynomial coefficient is not finite");
      break;
    }
  }
  if (r.ok()) fit_method_.clear();
  return r.status();
}

nlohmann::json PolyModel::describe() const {
  nlohmann::json j = {{"bands", settings_.bands},
                      {"coefficients_per_channel", basis_->size()},
                      {"window", window_name(settings_.window)},
                      {"fit", fit_name(settings_.fit)},
                      {"orthonormal", basis_->orthonormal()},
                      {"basis_domain", std::string(to_string(basis_->domain()))}};
  if (!fit_method_.empty()) j["fit_method"] = fit_method_;
  if (!settings_.variant_name.empty()) j["variant"] = settings_.variant_name;
  return j;
}

std::vector<ParamInfo> poly_params(bool orthonormal) {
  std::vector<ParamInfo> p = {
      {"bands", "number of bands n (default: the largest that fits the budget)", "", {}},
      {"window", "none, or Lanczos windowing of the coefficients (survey Eq. 10) against ringing", "none",
       {"none", "lanczos"}},
  };
  if (orthonormal) {
    p.push_back({"fit", "project: quadrature over the samples (Eq. 9); lsq: least squares over the samples",
                 "project", {"project", "lsq"}});
  } else {
    p.push_back({"fit", "lsq: least squares over the samples (the basis is not orthogonal)", "lsq", {"lsq"}});
  }
  return p;
}

Result<std::unique_ptr<Model>> create_poly_model(
    ModelParams& params, const ModelContext& context, const PolyFamilyTraits& traits, bool orthonormal,
    const std::function<std::unique_ptr<Model>(int bands, PolyFit fit, PolyWindow window)>& make) {
  const std::string name(format::to_string(traits.kind));
  const auto bands = params.get_int("bands", 1, traits.max_bands);
  const auto window_choice = params.get_choice("window", {"none", "lanczos"});
  const PolyWindow window = window_choice && *window_choice == "lanczos" ? PolyWindow::kLanczos : PolyWindow::kNone;
  PolyFit fit = orthonormal ? PolyFit::kProject : PolyFit::kLeastSquares;
  if (params.has("fit")) {
    const auto choice = params.get_choice("fit", {"project", "lsq"});
    if (choice && *choice == "lsq") fit = PolyFit::kLeastSquares;
    if (choice && *choice == "project") {
      if (!orthonormal) {
        return Status::Invalid(name + ": fit=project needs an orthonormal basis and this one is not; use fit=lsq");
      }
      fit = PolyFit::kProject;
    }
  }
  if (bands) return make(static_cast<int>(*bands), fit, window);
  if (params.has("bands")) return Status::Invalid(name + ": bad bands");  // reported by params.finish()
  if (context.budget == 0) return Status::Invalid(name + ": give a byte budget (-b) or bands=N");
  if (context.precision == Precision::kQuantized) {
    // A quantized blob's size is known only after the fit. Take the bands whose f16 payload
    // would need kQuantizedHeadroom times the budget: the quantizer then zeroes the high bands
    // the budget cannot pay for, at a fraction of a bit each.
    constexpr size_t kQuantizedHeadroom = 4;
    int chosen = 1;
    for (int n = 1; n <= traits.max_bands; ++n) {
      auto m = make(n, fit, window);
      const auto* poly = dynamic_cast<const PolyModel*>(m.get());
      if (poly == nullptr || poly->basis().size() * context.channels * 2 > kQuantizedHeadroom * context.budget) break;
      chosen = n;
    }
    return make(chosen, fit, window);
  }
  return largest_within_budget(name, 1, traits.max_bands, context.budget,
                               [&](int n) { return make(n, fit, window); });
}

Result<std::unique_ptr<Model>> decode_poly_model(
    format::ByteReader& config, const ModelContext& context, const PolyFamilyTraits& traits,
    const std::function<Result<std::unique_ptr<Model>>(int bands, PolyFit fit, PolyWindow window, uint8_t variant)>&
        make) {
  const std::string name(format::to_string(traits.kind));
  const uint64_t bands = config.varint();
  const uint8_t flags = config.u8();
  const uint8_t variant = config.u8();
  if (!config.ok()) return config.status();
  if (bands < 1 || bands > static_cast<uint64_t>(traits.max_bands)) {
    return Status::Corrupt(name + ": band count " + std::to_string(bands) + " out of range [1, " +
                           std::to_string(traits.max_bands) + "]");
  }
  if ((flags & ~kKnownFlags) != 0) {
    return Status::Corrupt(name + ": reserved config flag bits set (flags = " + std::to_string(flags) + ")");
  }
  const PolyWindow window = (flags & kFlagLanczos) ? PolyWindow::kLanczos : PolyWindow::kNone;
  const PolyFit fit = (flags & kFlagLeastSquares) ? PolyFit::kLeastSquares : PolyFit::kProject;
  auto model = make(static_cast<int>(bands), fit, window, variant);
  if (!model.ok()) return model.status();
  const auto* poly = dynamic_cast<const PolyModel*>(model.value().get());
  if (poly != nullptr && fit == PolyFit::kProject && !poly->basis().orthonormal()) {
    return Status::Corrupt(name + ": config says fit=project, but this basis is not orthonormal");
  }
  return model;
}

}  // namespace sphc
