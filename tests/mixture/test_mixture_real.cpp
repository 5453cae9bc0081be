// Mixture fits on the real maps of ../shared/data (skipped when absent). Targets are
// area-averaged to a few thousand pixels so that the whole [mixture] set stays fast.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "codec/encode.h"
#include "mixture/ceres_fit.h"
#include "mixture/kernels.h"
#include "mixture/lsq.h"
#include "mixture/mixture_model.h"
#include "mixture/restarts.h"
#include "mixture/seeding.h"
#include "target/target.h"
#include "mixture_test_util.h"

using namespace sphc;
using namespace sphc::mixture;

namespace {

void check_every_kernel_em(const SphericalImage& img, Domain domain, const std::string& what) {
  for (KernelType k : all_kernels()) {
    EncodeOptions eo;
    eo.spec = "mix:kernel=" + std::string(to_string(k)) + ",lobes=6,fit=em";
    eo.context.domain = domain;
    auto r = encode_image(img, eo);
    INFO(what << " " << eo.spec << " " << to_string(domain));
    REQUIRE(r.ok());
    CHECK(std::isfinite(r->metrics.rmse));
    CHECK(std::isfinite(r->metrics.ssim));
    float v[3];
    for (const Vec3& d : {Vec3(0, 0, 1), Vec3(0, 0, -1), normalize(Vec3(1, 2, 0.01))}) {
      r->model->eval(d, v);
      for (int c = 0; c < img.channels(); ++c) CHECK(std::isfinite(v[c]));
    }
  }
}

}  // namespace

TEST_CASE("every kernel x em fits real HDR, LDR and NDF maps without NaN", "[mixture]") {
  if (!testing::have_data()) {
    WARN("skipped: ../shared/data not found");
    return;
  }
  const std::string dir = testing::data_dir();
  // HDR equirect with a sun (delta-like peak), both domains.
  auto hdr = testing::load_small(dir + "/hdr/blender-sunrise.exr", 64, 32);
  REQUIRE(hdr.has_value());
  check_every_kernel_em(*hdr, Domain::kSphere, "hdr");
  check_every_kernel_em(*hdr, Domain::kHemisphere, "hdr");
  // LDR six-face folder (Quake names, 8-bit), reduced to 12^2 faces.
  auto ldr = testing::load_small(dir + "/ldr/redeclipse-skyboxes-clouds", 12, 0);
  REQUIRE(ldr.has_value());
  check_every_kernel_em(*ldr, Domain::kSphere, "ldr");
  // A 1-channel NDF: mass on the upper hemisphere, nearly none below.
  auto ndf = testing::load_small(dir + "/ndf/bunny00", 12, 0);
  REQUIRE(ndf.has_value());
  REQUIRE(ndf->channels() == 1);
  check_every_kernel_em(*ndf, Domain::kSphere, "ndf");
  check_every_kernel_em(*ndf, Domain::kHemisphere, "ndf");
}

// A reduced version of the survey's robustness study (Fig. 21): 3 random-init Ceres fits on a
// 32 x 16 map instead of 12 on full maps. The full study is `bench_mixture --fig21` (figures
// in docs/mixture.md).
TEST_CASE("reduced Fig. 21: reduce-em against srbf and 3 random-init Ceres fits on real HDR", "[mixture]") {
  if (!testing::have_data()) {
    WARN("skipped: ../shared/data not found");
    return;
  }
  auto hdr = testing::load_small(testing::data_dir() + "/hdr/pmndrs-sunset.exr", 32, 16);
  REQUIRE(hdr.has_value());
  auto rmse = [&](const std::string& spec) {
    EncodeOptions eo;
    eo.spec = spec;
    auto r = encode_image(*hdr, eo);
    REQUIRE(r.ok());
    return r->metrics.rmse;
  };
  const double reduce = rmse("mix:kernel=cos,lobes=16,fit=reduce-em");
  const double srbf = rmse("srbf:kernel=cos,lobes=16");
  auto ceres = fit_restarts(*hdr, "mix:kernel=cos,lobes=16,fit=ceres", ModelContext{}, 3, 2);
  REQUIRE(ceres.ok());
  INFO("reduce-em " << reduce << " srbf " << srbf << " ceres min/median/max " << ceres->min << "/" << ceres->median << "/"
                    << ceres->max);
  CHECK(reduce < srbf);
  CHECK(ceres->rmse.size() == 3);
  CHECK(ceres->min <= ceres->median);
  // Different seeds start from different lobes: the fits must differ.
  CHECK(ceres->min < ceres->max);
  // The survey's claim reduce-em < median Ceres does not hold for our Ceres (exact Jacobians,
  // per-pixel L2 objective, 60 LM iterations); docs/mixture.md gives the figures. Reported,
  // not asserted. What docs/mixture.md explains it by is asserted: stopped at 10 iterations,
  // Ceres from the same random starts is worse than reduce-em (the survey's ordering), and
  // Ceres started from the reduce-em result is better than the median random start (the
  // reduction is a good start; EM's likelihood objective is not the RMSE).
  const Target target(*hdr, Domain::kSphere);
  const FitSamples samples = samples_at_most(target, 6 * 24 * 24);
  std::vector<double> short_runs;
  for (uint64_t seed = 0; seed < 3; ++seed) {
    Mixture m(KernelType::kCos, hdr->channels());
    m.set_lobes(random_lobes(KernelType::kCos, 16, samples, seed));
    CeresFitOptions co;
    co.max_iterations = 10;
    REQUIRE(fit_ceres(m, samples, co, nullptr).ok());
    short_runs.push_back(sample_rmse(m, samples, 1));
  }
  std::sort(short_runs.begin(), short_runs.end());
  EncodeOptions eo;
  eo.spec = "mix:kernel=cos,lobes=16,fit=reduce-em";
  auto reduced = encode_image(*hdr, eo);
  REQUIRE(reduced.ok());
  Mixture polished = dynamic_cast<const MixtureModel&>(*reduced->model).mixture();
  REQUIRE(fit_ceres(polished, samples, CeresFitOptions{}, nullptr).ok());
  const double polished_rmse = sample_rmse(polished, samples, 1);
  INFO("ceres at 10 iterations: median " << short_runs[1] << "; reduce-em + ceres " << polished_rmse);
  CHECK(short_runs[1] > reduce);
  CHECK(polished_rmse < ceres->median);
  WARN("reduced Fig. 21: reduce-em " << reduce << ", srbf " << srbf << ", ceres min/median/max " << ceres->min << "/"
                                     << ceres->median << "/" << ceres->max);
}
