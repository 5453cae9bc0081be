#include "grid/grid_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"
#include "grid/cell_walk.h"
#include "grid/least_squares.h"
#include "model/registry.h"

namespace sphc {

GridFit read_grid_fit(ModelParams& params) {
  const auto fit = params.get_choice("fit", {"area", "lsq"});
  return fit && *fit == "lsq" ? GridFit::kLeastSquares : GridFit::kArea;
}

ParamInfo grid_fit_param() {
  return {"fit", "area: footprint average (survey's resampling); lsq: least squares under the interpolation",
          "area", {"area", "lsq"}};
}

void set_sized_grid_factory(ModelFamily& family, int max_size, const std::string& size_noun, SizedGridMaker make) {
  const std::string name = family.name;
  family.create = [name, max_size, make](ModelParams& params, const ModelContext& context)
      -> Result<std::unique_ptr<Model>> {
    const auto size = params.get_int("size", 1, max_size);
    const GridFit fit = read_grid_fit(params);
    if (size) return make(context, fit, static_cast<int>(*size));
    if (params.has("size")) return Status::Invalid(name + ": bad size");  // params.finish() says why
    if (context.budget == 0) return Status::Invalid(name + ": give a byte budget (-b) or size=N");
    return largest_within_budget(name, 1, max_size, context.budget, [&](int n) { return make(context, fit, n); });
  };
  family.decode = [name, max_size, size_noun, make](format::ByteReader& config, const ModelContext& context)
      -> Result<std::unique_ptr<Model>> {
    const uint64_t size = config.varint();
    if (!config.ok()) return config.status();
    if (size < 1 || size > static_cast<uint64_t>(max_size)) {
      return Status::Corrupt(name + ": " + size_noun + " " + std::to_string(size) + " out of range [1, " +
                             std::to_string(max_size) + "]");
    }
    return make(context, GridFit::kArea, static_cast<int>(size));
  };
}

void GridModel::eval(const Vec3& d, float* out) const {
  if (values_.empty()) {
    std::fill(out, out + channels(), 0.0f);
    return;
  }
  Tap t[kMaxTaps];
  const int n = taps(d, t);
  const int c = channels();
  for (int ch = 0; ch < c; ++ch) {
    double v = 0;
    for (int k = 0; k < n; ++k) v += t[k].weight * values_[static_cast<size_t>(t[k].index) * c + ch];
    out[ch] = static_cast<float>(v);
  }
}

namespace {

int largest_tap(const Tap* t, int n) {
  int best = 0;
  for (int k = 1; k < n; ++k) {
    if (t[k].weight > t[best].weight) best = k;
  }
  return best;
}

// Adds a run of n samples of one cell, solid angles w[k] and values v[k * c + ch], to the
// cell's sums sum[ch] and weight, in sample order (the order the per-sample loop had, so the
// sums are the same numbers). C = c keeps the sums in registers; C = 0: any c.
template <int C>
void add_run(const double* w, const float* v, size_t n, int c, double* sum, double& weight) {
  if constexpr (C == 0) {
    for (size_t k = 0; k < n; ++k, v += c) {
      for (int ch = 0; ch < c; ++ch) sum[ch] += w[k] * v[ch];
      weight += w[k];
    }
  } else {
    double r[C], total = weight;
    for (int ch = 0; ch < C; ++ch) r[ch] = sum[ch];
    for (size_t k = 0; k < n; ++k, v += C) {
      for (int ch = 0; ch < C; ++ch) r[ch] += w[k] * v[ch];
      total += w[k];
    }
    for (int ch = 0; ch < C; ++ch) sum[ch] = r[ch];
    weight = total;
  }
}

}  // namespace

uint32_t GridModel::cell(const Vec3& d) const {
  Tap t[kMaxTaps];
  const int n = taps(d, t);
  return t[largest_tap(t, n)].index;
}

Status GridModel::fit(const Target& target, const FitOptions& options, FitSummary* summary) {
  if (target.channels() != channels()) return Status::Invalid("target has a different channel count than the model");
  allocate();
  if (fit_method_ == GridFit::kLeastSquares) {
    SPHC_RETURN_IF_ERROR(least_squares_values(target, *this, TapEvaluation::kBlocks, options.threads, values_));
    if (summary) summary->method = "least squares (sparse LDLT)";
  } else {
    SPHC_RETURN_IF_ERROR(fit_area(target, options));
    if (summary) summary->method = "area average";
  }
  if (quantized()) return quantize_to_budget(summary);
  return Status::Ok();
}

Status GridModel::fit_area(const Target& target, const FitOptions& options) {
  const size_t m = support_count();
  const int c = channels();
  struct Acc {
    std::vector<double> sum, weight;
  };
  // Chunks accumulate into their own arrays only when the grid is small relative to the
  // chunk; otherwise one pass in order keeps memory at O(m).
  const CellWalk walk(target, *this);
  const size_t chunk_samples = std::max<size_t>(65536, 4 * m);
  const size_t chunk = (chunk_samples + walk.samples_per_unit() - 1) / walk.samples_per_unit();
  const double* solid_angle = target.solid_angles().data();
  Acc total = parallel_reduce(
      walk.unit_count(), chunk, options.threads, Acc{},
      [&](size_t begin, size_t end) {
        Acc a{std::vector<double>(m * c, 0.0), std::vector<double>(m, 0.0)};
        // A run's values are consecutive (CellWalk::walk).
        walk.walk(begin, end, [&](uint32_t cell, size_t s, size_t n) {
          double* sum = a.sum.data() + static_cast<size_t>(cell) * c;
          switch (c) {
            case 1: add_run<1>(solid_angle + s, target.value(s), n, c, sum, a.weight[cell]); break;
            case 3: add_run<3>(solid_angle + s, target.value(s), n, c, sum, a.weight[cell]); break;
            case 4: add_run<4>(solid_angle + s, target.value(s), n, c, sum, a.weight[cell]); break;
            default: add_run<0>(solid_angle + s, target.value(s), n, c, sum, a.weight[cell]); break;
          }
        });
        return a;
      },
      [&](Acc a, const Acc& b) {
        if (a.sum.empty()) return b;
        for (size_t i = 0; i < a.sum.size(); ++i) a.sum[i] += b.sum[i];
        for (size_t i = 0; i < a.weight.size(); ++i) a.weight[i] += b.weight[i];
        return a;
      });
  if (total.sum.empty()) return Status::Invalid("the target has no samples in the domain");
  std::vector<float> lookup(c);
  for (size_t i = 0; i < m; ++i) {
    if (total.weight[i] > 0) {
      for (int ch = 0; ch < c; ++ch) values_[i * c + ch] = static_cast<float>(total.sum[i * c + ch] / total.weight[i]);
    } else {
      target.lookup(support_direction(i), lookup.data());
      for (int ch = 0; ch < c; ++ch) values_[i * c + ch] = lookup[ch];
    }
  }
  return Status::Ok();
}

void GridModel::write_payload(format::ByteWriter& w) const {
  if (quantized()) {
    w.u16(step_code_);
    w.append(coded_);
    return;
  }
  const size_t count = support_count() * channels();
  for (size_t i = 0; i < count; ++i) w.value(values_.empty() ? 0.0f : values_[i], context().precision);
}

Status GridModel::read_payload(format::ByteReader& r) {
  if (quantized()) return read_quantized(r);
  const size_t unit = format::bytes_per_value(context().precision);
  if (!r.remaining_at_least(support_count() * channels(), unit, "grid values")) return r.status();
  allocate();
  for (float& v : values_) {
    v = r.value(context().precision);
    if (!std::isfinite(v)) {
      r.fail("a grid value is not finite");
      break;
    }
  }
  return r.status();
}

nlohmann::json GridModel::describe() const {
  return {{"supports", support_count()}, {"fit", fit_name()}};
}

}  // namespace sphc
