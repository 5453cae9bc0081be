// mix: every lobe parameter fitted (survey Sec. 5.4-5.6).
#include "mixture/families.h"
#include "mixture/family_params.h"

namespace sphc {

ModelFamily mix_family() {
  using namespace mixture;
  ModelFamily f;
  f.name = "mix";
  f.kind = ModelKind::kMixture;
  f.summary = "lobe mixture, all parameters fitted (lsq, ceres, ceres-interleaved, em, reduce-em, west-em)";
  f.section = "5";
  f.params = {kernel_param(false),
              {"fit", "fitter: weights only, Ceres (Sec. 5.4), EM (5.5), reduction + EM (5.6)", "reduce-em", fitter_names()},
              lobes_param(kMaxMixLobes), nonneg_param()};
  f.domains = {Domain::kSphere, Domain::kHemisphere};
  f.quantized = true;  // mixture_quantized.cpp
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    MixtureConfig config;
    const auto kernel = params.get_choice("kernel", kernel_names());
    if (params.has("kernel") && !kernel) return Status::Invalid("mix: unknown kernel");
    config.kernel = kernel ? *kernel_from_string(*kernel) : KernelType::kVmf;
    const auto fit = params.get_choice("fit", fitter_names());
    if (params.has("fit") && !fit) return Status::Invalid("mix: unknown fit");
    config.fitter = fit ? *fitter_from_string(*fit) : Fitter::kReduceEm;
    return create_mixture(params, context, config, kMaxMixLobes);
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) {
    return decode_mixture_config(config, context, false);
  };
  return f;
}

}  // namespace sphc
