// The sweep engine and the auto-selection on small synthetic maps (always run), checked against
// independent measurements.
#include <catch2/catch.hpp>
#include <cmath>

#include "codec/codec.h"
#include "codec/encode.h"
#include "eval/auto_select.h"
#include "eval/sweep.h"
#include "model/registry.h"

using namespace sphc;
using namespace sphc::eval;

namespace {

// A smooth sky with a bright sun: the hard case of HDR maps in small form.
std::shared_ptr<const SphericalImage> synthetic_sky(int width = 64) {
  auto image = std::make_shared<SphericalImage>(SphericalImage::equirect(width, width / 2, 3));
  for (size_t p = 0; p < image->pixel_count(); ++p) {
    const Vec3 d = image->pixel_direction(p);
    const double sun = std::exp(30.0 * (0.6 * d.x + 0.8 * d.z - 1.0));
    float* v = image->pixel(p);
    v[0] = static_cast<float>(0.5 + 0.3 * d.z + 6 * sun);
    v[1] = static_cast<float>(0.4 + 0.2 * d.x + 4 * sun);
    v[2] = static_cast<float>(0.3 + 0.1 * d.y + 2 * sun);
  }
  return image;
}

SweepInput input_of(std::shared_ptr<const SphericalImage> image, const std::string& name) {
  return {name, dataset_of(name), std::move(image), ""};
}

// RMSE of a blob against the image, computed here from scratch: decode, evaluate each pixel
// centre, average the squared differences over pixels and channels (sphere domain).
double independent_rmse(const std::vector<uint8_t>& blob, const SphericalImage& image) {
  auto decoded = decode_blob(blob);
  REQUIRE(decoded.ok());
  std::vector<float> out(static_cast<size_t>(image.channels()));
  double sum = 0;
  for (size_t p = 0; p < image.pixel_count(); ++p) {
    decoded->model->eval(image.pixel_direction(p), out.data());
    for (int c = 0; c < image.channels(); ++c) sum += std::pow(double(out[c]) - image.pixel(p)[c], 2);
  }
  return std::sqrt(sum / static_cast<double>(image.pixel_count() * image.channels()));
}

}  // namespace

TEST_CASE("a sweep gives one row per input x spec x budget, in order, for any job count", "[eval]") {
  const auto sky = synthetic_sky();
  const std::vector<SweepInput> inputs = {input_of(sky, "sets/a/sky.exr"), input_of(sky, "sets/b/sky2.exr"),
                                          {"missing.exr", ".", nullptr, "missing.exr: no such file"}};
  SweepOptions options;
  options.specs = {"cube:fit=area", "cube:fit=lsq"};
  options.budgets = {40, 300, 1200};
  options.lookup_directions = 256;
  REQUIRE(validate(options).ok());
  size_t callbacks = 0;
  const auto rows = run_sweep(inputs, options, [&](size_t, const SweepRow&) { ++callbacks; });
  REQUIRE(rows.size() == 18);
  CHECK(callbacks == 18);
  for (size_t i = 0; i < rows.size(); ++i) {
    const SweepRow& r = rows[i];
    INFO(i << " " << r.input << " " << r.spec << " " << r.budget << " " << r.error);
    CHECK(r.input == inputs[i / 6].name);
    CHECK(r.spec == options.specs[i / 3 % 2]);
    CHECK(r.budget == options.budgets[i % 3]);
    if (i >= 12) {
      CHECK(r.status == RowStatus::kFailed);  // the unreadable input fails its rows, the rest goes on
      CHECK(r.error.find("no such file") != std::string::npos);
    } else if (r.budget == 40) {
      CHECK(r.status == RowStatus::kSkipped);  // no cube fits 40 bytes with three channels
    } else {
      REQUIRE(r.status == RowStatus::kOk);
      CHECK(r.bytes <= r.budget);
      CHECK(r.payload_bytes < r.bytes);
      CHECK(r.model.rfind("cube:size=", 0) == 0);
      CHECK(r.rmse > 0);
      CHECK(r.rmse_sa > 0);
      CHECK(r.ssim > 0);
      CHECK(r.ssim <= 1);
      CHECK(r.encode_s > 0);
      CHECK(r.decode_s > 0);
      CHECK(r.lookup_ns > 0);
    }
  }
  CHECK(rows[0].dataset == "a");
  CHECK(rows[6].dataset == "b");
  // More bytes, less error; least squares does no worse than the area average.
  CHECK(rows[2].rmse < rows[1].rmse);
  CHECK(rows[5].rmse <= rows[2].rmse * 1.0001);

  // Same rows with two jobs, except for the timings.
  options.jobs = 2;
  const auto again = run_sweep(inputs, options);
  REQUIRE(again.size() == rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    CHECK(again[i].status == rows[i].status);
    CHECK(again[i].model == rows[i].model);
    CHECK(again[i].bytes == rows[i].bytes);
    CHECK(again[i].rmse == rows[i].rmse);
    CHECK(again[i].ssim == rows[i].ssim);
  }
}

TEST_CASE("restarts report rmse quantiles, a deterministic model gives equal values", "[eval]") {
  const auto sky = synthetic_sky(32);
  SweepOptions options;
  options.specs = {"cube"};
  options.budgets = {600};
  options.restarts = 3;
  options.lookup_directions = 64;
  const auto row = evaluate_row(input_of(sky, "sky.exr"), "cube", 600, options, 1);
  REQUIRE(row.status == RowStatus::kOk);
  REQUIRE(row.restarts);
  CHECK(row.restarts->count == 3);
  CHECK(row.restarts->rmse.min == row.rmse);
  CHECK(row.restarts->rmse.max == row.rmse);
  CHECK(row.restarts->rmse.median == row.rmse);
}

TEST_CASE("sweep options are validated before any work", "[eval]") {
  SweepOptions options;
  options.specs = {"cube"};
  options.budgets = {1024};
  CHECK(validate(options).ok());
  options.budgets = {0};
  CHECK_FALSE(validate(options).ok());
  options.budgets = {1024};
  options.specs = {"no-such-model"};
  CHECK(validate(options).message().find("no-such-model") != std::string::npos);
  options.specs = {"cube:bogus=1"};
  CHECK_FALSE(validate(options).ok());
  options.specs = {"cube"};
  options.domain = Domain::kHemisphere;  // the cube is a sphere-only model
  CHECK_FALSE(validate(options).ok());
  options.domain = Domain::kSphere;
  options.restarts = 0;
  CHECK_FALSE(validate(options).ok());
}

TEST_CASE("lookup directions are a fixed unit set inside the domain", "[eval]") {
  const auto a = lookup_directions(500, Domain::kHemisphere), b = lookup_directions(500, Domain::kHemisphere);
  REQUIRE(a.size() == 500);
  double mean_z = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].x == b[i].x);
    CHECK(std::sqrt(a[i].x * a[i].x + a[i].y * a[i].y + a[i].z * a[i].z) == Approx(1.0).epsilon(1e-12));
    CHECK(a[i].z >= 0);
    mean_z += a[i].z / 500;
  }
  CHECK(mean_z == Approx(0.5).margin(0.05));  // uniform on the hemisphere: E[z] = 1/2
}

TEST_CASE("auto-selection: the smallest blob meeting --max-rmse, no larger than the sweep's best", "[eval]") {
  const auto sky = synthetic_sky();
  SweepOptions sweep;
  sweep.specs = {"cube", "cube:fit=lsq"};
  sweep.budgets = {300, 700, 1500, 3000};
  sweep.lookup_directions = 16;
  const auto rows = run_sweep({input_of(sky, "sky.exr")}, sweep);
  // The target: the error of the 1500-byte area cube; the best sweep row meeting it.
  const double target = rows[2].rmse;
  size_t best_row_bytes = SIZE_MAX;
  for (const auto& r : rows) {
    if (r.status == RowStatus::kOk && r.rmse <= target) best_row_bytes = std::min(best_row_bytes, r.bytes);
  }
  SelectionOptions options;
  options.candidates = sweep.specs;
  options.target.max_rmse = target;
  options.target.max_bytes = 4000;
  std::vector<std::string> log;
  options.explain = [&](const std::string& m) { log.push_back(m); };
  auto selection = select_model(*sky, options);
  REQUIRE(selection.ok());
  const auto& chosen = selection->chosen;
  CHECK(chosen.blob.size() <= best_row_bytes);
  CHECK(chosen.metrics.rmse <= target);
  CHECK(independent_rmse(chosen.blob, *sky) <= target * (1 + 1e-6));
  CHECK(independent_rmse(chosen.blob, *sky) == Approx(chosen.metrics.rmse).epsilon(1e-4));
  REQUIRE(selection->ranking.size() == 2);
  CHECK(selection->ranking[0].candidate == selection->chosen_candidate);
  CHECK(selection->ranking[0].bytes == chosen.blob.size());
  CHECK(selection->fits > 0);
  CHECK_FALSE(log.empty());
  // Fewer fits than a brute-force walk over every size up to the ceiling.
  CHECK(selection->fits < 2 * 20);
}

TEST_CASE("auto-selection skips families that cannot win, without fitting them", "[eval]") {
  const auto sky = synthetic_sky(32);
  SelectionOptions options;
  options.candidates = {"cube", "cube:size=20"};  // the second needs 6*400*3*4 bytes at least
  options.target.max_rmse = 10.0;                 // met by the smallest cube
  std::vector<std::string> log;
  options.explain = [&](const std::string& m) { log.push_back(m); };
  auto selection = select_model(*sky, options);
  REQUIRE(selection.ok());
  CHECK(selection->chosen_candidate == "cube");
  const auto skipped = std::find_if(selection->ranking.begin(), selection->ranking.end(),
                                    [](const CandidateReport& r) { return r.candidate == "cube:size=20"; });
  REQUIRE(skipped != selection->ranking.end());
  CHECK(skipped->outcome == CandidateOutcome::kCannotWin);
  CHECK(skipped->fits == 0);
  bool explained = false;
  for (const auto& m : log) explained = explained || (m.find("cube:size=20: skipped") != std::string::npos);
  CHECK(explained);
}

TEST_CASE("auto-selection: unreachable targets are errors, --max-bytes alone gives the lowest error", "[eval]") {
  const auto sky = synthetic_sky(32);
  SelectionOptions options;
  options.candidates = {"cube", "cube:fit=lsq"};
  options.target.max_rmse = 1e-9;
  options.target.max_bytes = 600;
  auto none = select_model(*sky, options);
  REQUIRE_FALSE(none.ok());
  CHECK(none.status().message().find("no candidate model meets rmse <= 1e-09 within 600 bytes") != std::string::npos);

  options.target.max_rmse.reset();
  auto lowest = select_model(*sky, options);
  REQUIRE(lowest.ok());
  CHECK(lowest->mode == "lowest rmse within max bytes");
  CHECK(lowest->chosen.blob.size() <= 600);
  for (const auto& r : lowest->ranking) CHECK(lowest->chosen.metrics.rmse <= r.metrics.rmse);

  // The default target of -m auto is relative to the input's level.
  CHECK(input_rms(*sky, Domain::kSphere) > 0.3);
}

TEST_CASE("default candidates: every registered family of the domain, grids also with fit=lsq", "[eval]") {
  const auto sphere = default_candidates(Domain::kSphere);
  CHECK(std::find(sphere.begin(), sphere.end(), "cube") != sphere.end());
  CHECK(std::find(sphere.begin(), sphere.end(), "cube:fit=lsq") != sphere.end());
  for (const auto& family : Registry::instance().families()) {
    const bool sphere_ok = std::find(family.domains.begin(), family.domains.end(), Domain::kSphere) != family.domains.end();
    CHECK((std::find(sphere.begin(), sphere.end(), family.name) != sphere.end()) == sphere_ok);
  }
  for (const auto& spec : default_candidates(Domain::kHemisphere)) CHECK(spec.rfind("cube", 0) != 0);
}
