// sphc metrics: compare two spherical images; exit 0 within threshold, 1 over, 2 on error.
#include <spdlog/spdlog.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "cli/common.h"
#include "cli/input_options.h"
#include "core/parallel.h"
#include "image/io.h"
#include "metrics/metrics.h"

namespace sphc::cli {
namespace {

struct MetricsCommandOptions {
  std::string reference, test;
  std::string domain = "sphere";
  bool json = false;
  double max_rmse = std::numeric_limits<double>::quiet_NaN();
  double min_ssim = std::numeric_limits<double>::quiet_NaN();
  int threads = 0;
  ImageInputOptions image;
};

int run_metrics(const MetricsCommandOptions& o) {
  const auto domain = domain_from_string(o.domain);
  if (!domain) { spdlog::error("--domain {}: expected sphere or hemi", o.domain); return kExitUsage; }
  auto read = o.image.read_options();
  if (!read.ok()) { spdlog::error("{}", read.status().message()); return kExitUsage; }
  auto a = read_spherical_image(o.reference, read.value());
  if (!a.ok()) { spdlog::error("{}", a.status().message()); return kExitUsage; }
  auto b = read_spherical_image(o.test, read.value());
  if (!b.ok()) { spdlog::error("{}", b.status().message()); return kExitUsage; }
  const int threads = resolve_threads(o.threads);
  SphericalImage test = std::move(b->image);
  bool resampled = false;
  if (!same_layout(a->image, test)) {
    if (a->image.channels() != test.channels()) {
      spdlog::error("{} has {} channels, {} has {}", o.reference, a->image.channels(), o.test, test.channels());
      return kExitUsage;
    }
    // Different layouts: the test image is sampled bilinearly at the reference's pixel centres.
    SphericalImage at_reference = a->image;
    at_reference.fill([&](const Vec3& d, float* out) { test.lookup(d, out); });
    test = std::move(at_reference);
    resampled = true;
  }
  auto m = compare_images(a->image, test, *domain, threads);
  if (!m.ok()) { spdlog::error("{}", m.status().message()); return kExitUsage; }
  const bool over_rmse = !std::isnan(o.max_rmse) && !(m->rmse <= o.max_rmse);
  const bool under_ssim = !std::isnan(o.min_ssim) && !(m->ssim >= o.min_ssim);
  if (o.json) {
    nlohmann::json j{{"reference", o.reference}, {"test", o.test},       {"domain", o.domain},
                     {"rmse", m->rmse},          {"rmse_sa", m->rmse_sa}, {"ssim", m->ssim},
                     {"resampled", resampled},   {"pass", !over_rmse && !under_ssim}};
    print_json(j, false);
  } else {
    std::printf("rmse %.6g\nrmse_sa %.6g\nssim %.6f\n", m->rmse, m->rmse_sa, m->ssim);
  }
  if (over_rmse) spdlog::warn("rmse {:.6g} is over --max-rmse {:.6g}", m->rmse, o.max_rmse);
  if (under_ssim) spdlog::warn("ssim {:.6f} is under --min-ssim {:.6f}", m->ssim, o.min_ssim);
  return over_rmse || under_ssim ? kExitFailed : kExitOk;
}

}  // namespace

Command add_metrics_command(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<MetricsCommandOptions>();
  CLI::App* sub = app.add_subcommand("metrics", "compare two spherical images (rmse, rmse_sa, ssim)");
  sub->add_option("reference", o->reference, "reference image (or folder of faces)")->required();
  sub->add_option("test", o->test, "image to compare (resampled if its layout differs)")->required();
  sub->add_option("--domain", o->domain, "sphere|hemi")->capture_default_str();
  sub->add_flag("--json", o->json, "JSON on stdout");
  sub->add_option("--max-rmse", o->max_rmse, "exit 1 when rmse is over this");
  sub->add_option("--min-ssim", o->min_ssim, "exit 1 when ssim is under this");
  sub->add_option("--threads", o->threads, "threads (default: all cores)");
  o->image.add_to(*sub);
  return {sub, [o] { return run_metrics(*o); }};
}

}  // namespace sphc::cli
