// The registry of model families and the factory from spec strings.
//
// Each family folder (grid/, poly/, mixture/, wavelet/) has a register_*(Registry&) function
// that adds its families; registry.cpp lists them all in one place.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "format/bytes.h"
#include "model/model.h"
#include "model/params.h"

namespace sphc {

struct ParamInfo {
  std::string key;
  std::string help;           // what it does, with units
  std::string default_value;  // "" when derived from the budget
  std::vector<std::string> choices;  // empty for numbers
};

struct ModelFamily {
  std::string name;        // spec name, equal to format::to_string(kind)
  ModelKind kind;
  std::string summary;     // one line
  std::string section;     // survey section, e.g. "3.2"
  std::vector<ParamInfo> params;
  std::vector<Domain> domains;
  // True when the family has a quantized, entropy-coded payload (Precision::kQuantized).
  bool quantized = false;
  // Builds an unfitted model: reads its keys from params, chooses its size from
  // context.budget (the largest that fits) or from explicit keys (error if over budget).
  // The caller calls params.finish() afterwards to reject unknown keys.
  std::function<Result<std::unique_ptr<Model>>(ModelParams& params, const ModelContext& context)> create;
  // Builds a model from a blob's config bytes; the payload is read by Model::read_payload.
  std::function<Result<std::unique_ptr<Model>>(format::ByteReader& config, const ModelContext& context)> decode;
};

class Registry {
 public:
  // The registry with every family of this build.
  static const Registry& instance();

  void add(ModelFamily family);
  const ModelFamily* find(const std::string& name) const;
  const ModelFamily* find(ModelKind kind) const;
  const std::vector<ModelFamily>& families() const { return families_; }

  // Parses the spec, checks the domain, builds the model for the context.
  Result<std::unique_ptr<Model>> create(const std::string& spec, const ModelContext& context) const;

 private:
  std::vector<ModelFamily> families_;
};

// Budget helper for families whose size grows with one integer n: the largest n in [lo, hi]
// for which make(n) builds a model whose blob fits context.budget. Blob size must grow with n.
Result<std::unique_ptr<Model>> largest_within_budget(
    const std::string& family, int lo, int hi, size_t budget,
    const std::function<std::unique_ptr<Model>(int n)>& make);

// Registration functions of the family folders.
void register_grid_models(Registry& registry);
void register_wavelet_models(Registry& registry);
void register_poly_models(Registry& registry);
void register_mixture_models(Registry& registry);

}  // namespace sphc
