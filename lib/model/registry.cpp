#include "model/registry.h"

#include <algorithm>
#include <cmath>

#include "format/blob.h"

namespace sphc {

const Registry& Registry::instance() {
  static const Registry registry = [] {
    Registry r;
    register_grid_models(r);
    register_wavelet_models(r);
    register_poly_models(r);
    register_mixture_models(r);
    return r;
  }();
  return registry;
}

void Registry::add(ModelFamily family) { families_.push_back(std::move(family)); }

const ModelFamily* Registry::find(const std::string& name) const {
  for (const auto& f : families_) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

const ModelFamily* Registry::find(ModelKind kind) const {
  for (const auto& f : families_) {
    if (f.kind == kind) return &f;
  }
  return nullptr;
}

Result<std::unique_ptr<Model>> Registry::create(const std::string& spec, const ModelContext& context) const {
  auto parsed = ModelParams::parse(spec);
  if (!parsed.ok()) return parsed.status();
  ModelParams& params = parsed.value();
  const ModelFamily* family = find(params.name());
  if (family == nullptr) {
    std::string names;
    for (const auto& f : families_) names += (names.empty() ? "" : ", ") + f.name;
    return Status::Invalid("unknown model \"" + params.name() + "\" (known: " + names + ")");
  }
  if (std::find(family->domains.begin(), family->domains.end(), context.domain) == family->domains.end()) {
    return Status::Unsupported("model " + family->name + " does not support the " +
                               std::string(to_string(context.domain)) + " domain");
  }
  if (context.precision == Precision::kQuantized && !family->quantized) {
    return Status::Unsupported("model " + family->name + " has no quantized form (--precision q); use f32 or f16");
  }
  auto model = family->create(params, context);
  SPHC_RETURN_IF_ERROR(params.finish());
  if (!model.ok()) return model.status();
  if (context.budget != 0) {
    const size_t bytes = model_blob_size(*model.value());
    if (bytes > context.budget) {
      return Status::Invalid(model.value()->spec() + " needs " + std::to_string(bytes) + " bytes, over the budget of " +
                             std::to_string(context.budget));
    }
  }
  return std::move(model.value());
}

namespace {
// The size that budget sizing compares with the budget: the blob itself, or for quantized
// configurations the f16 payload scaled down by the headroom.
size_t sizing_bytes(const Model& model) {
  if (model.context().precision == Precision::kQuantized && model.stored_value_count() > 0) {
    format::ByteWriter config;
    model.write_config(config);
    const double f16 = static_cast<double>(format::blob_size(config.size(), 2 * model.stored_value_count()));
    return static_cast<size_t>(std::ceil(f16 / kQuantizedHeadroom));
  }
  return model_blob_size(model);
}
}  // namespace

Result<std::unique_ptr<Model>> largest_within_budget(const std::string& family, int lo, int hi, size_t budget,
                                                     const std::function<std::unique_ptr<Model>(int n)>& make) {
  auto smallest = make(lo);
  const size_t smallest_bytes = sizing_bytes(*smallest);
  if (smallest_bytes > budget) {
    return Status::Invalid("budget of " + std::to_string(budget) + " bytes is too small for " + family +
                           ": its smallest configuration (" + smallest->spec() + ") needs " +
                           std::to_string(smallest_bytes) + " bytes");
  }
  // Galloping then bisection on the monotone blob size. Probing only sizes up to twice the
  // last fitting one keeps every probe's serialization O(budget): a first probe at hi / 2
  // would serialize a payload of gigabytes for large grids.
  int good = lo, bad = hi + 1;
  for (int n = std::max(lo + 1, 2 * lo); n <= hi; n = n > hi / 2 ? hi : 2 * n) {
    if (sizing_bytes(*make(n)) > budget) {
      bad = n;
      break;
    }
    good = n;
    if (n == hi) break;
  }
  while (bad - good > 1) {
    const int mid = good + (bad - good) / 2;
    if (sizing_bytes(*make(mid)) <= budget) good = mid;
    else bad = mid;
  }
  return make(good);
}

}  // namespace sphc
