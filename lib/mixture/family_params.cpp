#include "mixture/family_params.h"

namespace sphc::mixture {

ParamInfo kernel_param(bool isotropic_only) {
  std::vector<std::string> names;
  for (KernelType k : all_kernels()) {
    if (!isotropic_only || !is_anisotropic(k)) names.emplace_back(to_string(k));
  }
  return {"kernel", "lobe kernel (survey Sec. 5.1, 5.2)", "vmf", names};
}

ParamInfo lobes_param(int max_lobes) {
  return {"lobes", "number of lobes, 1.." + std::to_string(max_lobes) + " (default: the most that fit the budget)", "", {}};
}

ParamInfo nonneg_param() { return {"nonneg", "non-negative amplitudes (NNLS), 0 or 1", "0", {"0", "1"}}; }

Result<std::unique_ptr<Model>> create_mixture(ModelParams& params, const ModelContext& context, MixtureConfig config,
                                              int max_lobes) {
  const char* name = config.fixed_centers ? "srbf" : "mix";
  const auto lobes = params.get_int("lobes", 1, max_lobes);
  if (params.has("nonneg")) {
    const auto nonneg = params.get_bool("nonneg");
    if (!nonneg) return Status::Invalid(std::string(name) + ": nonneg must be 0 or 1");
    config.nonneg = *nonneg;
  }
  if (lobes) {
    config.lobes = static_cast<int>(*lobes);
    return std::unique_ptr<Model>(std::make_unique<MixtureModel>(context, config));
  }
  if (params.has("lobes")) return Status::Invalid(std::string(name) + ": bad lobes");  // detailed by params.finish()
  if (context.budget == 0) return Status::Invalid(std::string(name) + ": give a byte budget (-b) or lobes=N");
  config.lobes_from_budget = true;
  return largest_within_budget(name, 1, max_lobes, context.budget, [&](int n) {
    MixtureConfig c = config;
    c.lobes = n;
    return std::make_unique<MixtureModel>(context, c);
  });
}

}  // namespace sphc::mixture
