#include "poly/poly_model.h"

#include <algorithm>
#include <cmath>

#include "core/half.h"
#include "core/parallel.h"
#include "format/model_kind.h"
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
  SPHC_RETURN_IF_ERROR(set_coefficients(c));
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

void PolyModel::write_payload(format::ByteWriter& w) const {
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
