// Spec keys shared by the srbf and mix families.
#pragma once

#include <functional>
#include <memory>

#include "mixture/mixture_model.h"
#include "model/registry.h"

namespace sphc::mixture {

ParamInfo kernel_param(bool isotropic_only);
ParamInfo lobes_param(int max_lobes);
ParamInfo nonneg_param();

// Reads lobes=N and nonneg, then builds the model for the explicit count or the largest
// count within the budget.
Result<std::unique_ptr<Model>> create_mixture(ModelParams& params, const ModelContext& context, MixtureConfig config,
                                              int max_lobes);

}  // namespace sphc::mixture
