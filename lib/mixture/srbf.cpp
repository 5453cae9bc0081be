// srbf: fixed centres and widths, amplitudes by least squares (survey Sec. 5.3).
#include "mixture/families.h"
#include "mixture/family_params.h"

namespace sphc {

ModelFamily srbf_family() {
  using namespace mixture;
  ModelFamily f;
  f.name = "srbf";
  f.kind = ModelKind::kSrbf;
  f.summary = "spherical radial basis functions: fixed Golden-ratio/Hammersley centres, fitted amplitudes";
  f.section = "5.3";
  f.params = {kernel_param(true),
              {"centers", "centre set (survey Eq. 20 / Hammersley)", "golden", {"golden", "hammersley"}},
              lobes_param(kMaxSrbfLobes), nonneg_param()};
  f.domains = {Domain::kSphere, Domain::kHemisphere};
  f.quantized = true;  // mixture_quantized.cpp
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    MixtureConfig config;
    config.fixed_centers = true;
    const auto kernel = params.get_choice("kernel", kernel_param(true).choices);
    if (params.has("kernel") && !kernel) return Status::Invalid("srbf: kernel must be an isotropic kernel");
    config.kernel = kernel ? *kernel_from_string(*kernel) : KernelType::kVmf;
    const auto centers = params.get_choice("centers", {"golden", "hammersley"});
    if (params.has("centers") && !centers) return Status::Invalid("srbf: centers must be golden or hammersley");
    config.centers = centers && *centers == "hammersley" ? Centers::kHammersley : Centers::kGolden;
    return create_mixture(params, context, config, kMaxSrbfLobes);
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) {
    return decode_mixture_config(config, context, true);
  };
  return f;
}

}  // namespace sphc
