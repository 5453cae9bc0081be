// Auto-selection's screening on coarse copies (eval/auto_select.h) on a real sample: it skips
// candidates, the skipped ones really are worse than the pick when fitted in full, and the pick
// is the exhaustive search's. Also the 2x2 halving it screens on, and the sweep's per-row time cap.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <map>

#include "sample_maps.h"
#include "eval/auto_select.h"
#include "eval/sweep.h"
#include "image/downsample.h"
#include "image/io.h"

using namespace sphc;
using namespace sphc::eval;

namespace {

const SphericalImage& apartment() { return testing::apartment_sample(); }

const CandidateReport& report_for(const Selection& s, const std::string& candidate) {
  const auto it = std::find_if(s.ranking.begin(), s.ranking.end(), [&](const CandidateReport& r) { return r.candidate == candidate; });
  REQUIRE(it != s.ranking.end());
  return *it;
}

}  // namespace

TEST_CASE("halve_resolution: 2x2 block means, the per-pixel mean square splits into coarse and detail parts", "[eval][image]") {
  SphericalImage e = SphericalImage::equirect(8, 4, 2);
  for (size_t p = 0; p < e.pixel_count(); ++p) {
    e.pixel(p)[0] = static_cast<float>(p % 7);
    e.pixel(p)[1] = static_cast<float>((p * p) % 5) - 2.0f;
  }
  auto half = halve_resolution(e);
  REQUIRE(half);
  CHECK(half->width() == 4);
  CHECK(half->height() == 2);
  // Pixel (1, 1) of the copy averages pixels (2..3, 2..3).
  const float expect = 0.25f * (e.pixel(e.index(0, 2, 2))[0] + e.pixel(e.index(0, 3, 2))[0] + e.pixel(e.index(0, 2, 3))[0] +
                                e.pixel(e.index(0, 3, 3))[0]);
  CHECK(half->pixel(half->index(0, 1, 1))[0] == Approx(expect));
  // Mean square of the fine image >= mean square of the copy (the projection never adds energy).
  double fine = 0, coarse = 0;
  for (float v : e.data()) fine += double(v) * v;
  for (float v : half->data()) coarse += double(v) * v;
  CHECK(coarse / half->data().size() <= fine / e.data().size());
  // Cube faces halve face by face; odd sizes do not halve.
  SphericalImage c = SphericalImage::cube(4, 1);
  for (size_t p = 0; p < c.pixel_count(); ++p) c.pixel(p)[0] = static_cast<float>(p / 16);  // the face index
  auto hc = halve_resolution(c);
  REQUIRE(hc);
  CHECK(hc->geometry() == ImageGeometry::kCube);
  for (int f = 0; f < 6; ++f) CHECK(hc->pixel(hc->index(f, 1, 0))[0] == Approx(f));
  CHECK_FALSE(halve_resolution(SphericalImage::equirect(6, 3, 1)));
}

TEST_CASE("auto-selection --max-bytes: screening skips candidates without changing the pick", "[eval]") {
  const SphericalImage& image = apartment();
  SelectionOptions options;
  // sh@q wins at 1 KB on this map (rmse 0.34 against >= 0.62 for the rest); every one has a
  // configuration independent of the input's resolution, so all are screened.
  options.candidates = {"cube", "healpix:fit=lsq", "sh", "sh@q"};
  options.target.max_bytes = 1024;
  std::vector<std::string> log;
  options.explain = [&](const std::string& m) { log.push_back(m); };
  auto screened = select_model(image, options);
  REQUIRE(screened.ok());
  options.exhaustive = true;
  options.explain = nullptr;
  auto exhaustive = select_model(image, options);
  REQUIRE(exhaustive.ok());

  CHECK(screened->chosen_candidate == exhaustive->chosen_candidate);
  CHECK(screened->chosen.blob == exhaustive->chosen.blob);
  CHECK(exhaustive->fits == 4);
  CHECK(exhaustive->screen_fits == 0);
  CHECK(screened->screen_fits == 4);
  CHECK(screened->fits < exhaustive->fits);
  int skipped = 0;
  for (const CandidateReport& r : screened->ranking) {
    if (r.outcome != CandidateOutcome::kCannotWin) continue;
    ++skipped;
    CHECK(r.fits == 0);
    REQUIRE(r.screen_rmse);
    CHECK(r.reason.find("screened rmse") != std::string::npos);
    // The bound held: fitted in full, the skipped candidate is no better than its bound, and
    // worse than the pick.
    const CandidateReport& full = report_for(*exhaustive, r.candidate);
    CHECK(full.metrics.rmse >= (1 - kScreenMargin) * *r.screen_rmse);
    CHECK(full.metrics.rmse > exhaustive->chosen.metrics.rmse);
    const bool explained = std::any_of(log.begin(), log.end(), [&](const std::string& m) {
      return m.find(r.candidate + ": skipped, screened rmse") != std::string::npos;
    });
    CHECK(explained);
  }
  CHECK(skipped >= 2);
}

TEST_CASE("auto-selection --max-rmse: the screened gallop gives the exhaustive pick with fewer full fits", "[eval]") {
  const SphericalImage& image = apartment();
  SelectionOptions options;
  options.candidates = {"cube", "sh@q"};
  options.target.max_rmse = 0.45;  // sh@q meets it near 600 B, cube needs far more than the ceiling
  options.target.max_bytes = 3000;
  auto screened = select_model(image, options);
  REQUIRE(screened.ok());
  options.exhaustive = true;
  auto exhaustive = select_model(image, options);
  REQUIRE(exhaustive.ok());
  CHECK(screened->chosen_candidate == exhaustive->chosen_candidate);
  CHECK(screened->chosen.blob.size() == exhaustive->chosen.blob.size());
  CHECK(screened->chosen.metrics.rmse <= 0.45);
  CHECK(screened->screen_fits > 0);
  CHECK(screened->fits < exhaustive->fits);
}

TEST_CASE("sweep --row-timeout: rows in child processes give the same rows, a row over the cap times out", "[eval]") {
  auto image = std::make_shared<const SphericalImage>(*halve_resolution(apartment()));  // 256x128
  const SweepInput input{"apartment.exr", ".", image, ""};
  SweepOptions options;
  options.specs = {"cube", "sh:bands=4"};
  options.budgets = {256, 1024};
  options.lookup_directions = 16;
  const auto plain = run_sweep({input}, options);
  options.row_timeout_s = 60;
  const auto capped = run_sweep({input}, options);
  REQUIRE(plain.size() == capped.size());
  for (size_t i = 0; i < plain.size(); ++i) {
    CHECK(capped[i].status == plain[i].status);
    CHECK(capped[i].model == plain[i].model);
    CHECK(capped[i].bytes == plain[i].bytes);
    CHECK(capped[i].rmse == plain[i].rmse);  // JSON numbers round-trip doubles exactly
    CHECK(capped[i].ssim == plain[i].ssim);
  }
  // 64 lobes fitted by EM take seconds on this copy; the cap stops them within a fraction.
  options.specs = {"mix:lobes=64"};
  options.budgets = {4096};
  options.row_timeout_s = 0.3;
  const auto start = std::chrono::steady_clock::now();
  const auto stopped = run_sweep({input}, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  REQUIRE(stopped.size() == 1);
  CHECK(stopped[0].status == RowStatus::kTimedOut);
  CHECK(std::string(to_string(stopped[0].status)) == "timeout");
  CHECK(stopped[0].error.find("timed out after") != std::string::npos);
  CHECK(seconds < 5);
  // The sweep's budget: rows not started when it has run out are listed as timed out.
  options.row_timeout_s = 0;
  options.time_budget_s = 0.3;
  options.specs = {"mix:lobes=64", "cube"};
  const auto budgeted = run_sweep({input}, options);
  REQUIRE(budgeted.size() == 2);
  CHECK(budgeted[0].status == RowStatus::kTimedOut);
  CHECK(budgeted[1].status == RowStatus::kTimedOut);
  CHECK(budgeted[1].error.find("not started") != std::string::npos);
}
