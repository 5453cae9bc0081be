// Summaries, JSON/CSV reports and the baseline comparison on hand-made rows.
#include <catch2/catch.hpp>
#include <cmath>

#include "eval/baseline.h"
#include "eval/report.h"
#include "eval/summary.h"

using namespace sphc::eval;

namespace {

SweepRow ok_row(const std::string& input, const std::string& dataset, const std::string& spec, size_t budget,
                double rmse, double ssim, size_t bytes) {
  SweepRow r;
  r.input = input;
  r.dataset = dataset;
  r.spec = spec;
  r.model = spec + ":size=1";
  r.budget = budget;
  r.status = RowStatus::kOk;
  r.rmse = rmse;
  r.rmse_sa = rmse * 1.1;
  r.ssim = ssim;
  r.bytes = bytes;
  r.payload_bytes = bytes - 16;
  r.encode_s = 0.5;
  r.decode_s = 0.01;
  r.lookup_ns = 40;
  return r;
}

std::vector<SweepRow> sample_rows() {
  return {ok_row("hdr/a.exr", "hdr", "cube", 256, 0.1, 0.9, 200), ok_row("hdr/a.exr", "hdr", "cube", 1024, 0.05, 0.95, 900),
          ok_row("ndf/b", "ndf", "cube", 256, 0.4, 0.5, 100), ok_row("ndf/b", "ndf", "cube", 1024, 0.2, 0.7, 400)};
}

}  // namespace

TEST_CASE("dataset_of names the parent folder of files and face folders", "[eval]") {
  CHECK(dataset_of("../shared/data/hdr/sky.exr") == "hdr");
  CHECK(dataset_of("../shared/data/ndf/bunny00/") == "ndf");
  CHECK(dataset_of("/data/ldr/irrlicht") == "ldr");
  CHECK(dataset_of("sky.exr") == ".");
}

TEST_CASE("the summary holds geometric means over all inputs and per data set", "[eval]") {
  auto rows = sample_rows();
  SweepRow skipped = rows[0];
  skipped.input = "hdr/c.exr";
  skipped.status = RowStatus::kSkipped;
  rows.push_back(skipped);
  const auto summary = summarize(rows, {"cube"}, {256, 1024});
  REQUIRE(summary.size() == 6);  // all, hdr, ndf x 2 budgets
  CHECK(summary_datasets(summary) == std::vector<std::string>{kAllDatasets, "hdr", "ndf"});
  const SummaryPoint& all256 = summary[0];
  CHECK(all256.dataset == kAllDatasets);
  CHECK(all256.budget == 256);
  CHECK(all256.inputs == 2);
  CHECK(all256.skipped == 1);
  CHECK(all256.rmse == Approx(std::sqrt(0.1 * 0.4)));
  CHECK(all256.ssim == Approx(std::sqrt(0.9 * 0.5)));
  CHECK(all256.bytes == Approx(std::sqrt(200.0 * 100.0)));
  const SummaryPoint& ndf1024 = summary[5];
  CHECK(ndf1024.dataset == "ndf");
  CHECK(ndf1024.rmse == Approx(0.2));
  // One data set: only "all".
  const std::vector<SweepRow> one(rows.begin(), rows.begin() + 2);
  CHECK(summarize(one, {"cube"}, {256, 1024}).size() == 2);
}

TEST_CASE("JSON reports have every key and round-trip through rows_from_json", "[eval]") {
  auto rows = sample_rows();
  rows[1].restarts = RestartStats{3, five_numbers({0.05, 0.06, 0.07})};
  SweepRow failed = rows[0];
  failed.budget = 4096;
  failed.status = RowStatus::kFailed;
  failed.error = "fit diverged";
  rows.push_back(failed);
  SweepOptions options;
  options.specs = {"cube"};
  options.budgets = {256, 1024, 4096};
  const auto json = sweep_to_json(rows, summarize(rows, options.specs, options.budgets), options);
  REQUIRE(json["rows"].size() == rows.size());
  for (const char* key : {"input", "model", "budget", "bytes", "payload_bytes", "rmse", "rmse_sa", "ssim", "encode_s",
                          "decode_s", "lookup_ns", "status", "spec", "dataset"}) {
    INFO(key);
    CHECK(json["rows"][0].contains(key));
  }
  CHECK(json["rows"][1]["rmse_median"].get<double>() == Approx(0.06));
  CHECK(json["rows"][4]["rmse"].is_null());
  CHECK(json["rows"][4]["error"] == "fit diverged");
  CHECK(json["summary"][0]["rmse"].is_number());
  // Parse back what was written (via text, as --baseline does).
  auto back = rows_from_json(nlohmann::json::parse(json.dump()));
  REQUIRE(back.ok());
  REQUIRE(back->size() == rows.size());
  CHECK(back.value()[2].rmse == rows[2].rmse);
  CHECK(back.value()[2].spec == "cube");
  CHECK(back.value()[4].status == RowStatus::kFailed);
  // Malformed reports are refused with the row named.
  nlohmann::json bad = json;
  bad["rows"][1].erase("rmse");
  auto refused = rows_from_json(bad);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.status().message().find("row 1") != std::string::npos);
  CHECK_FALSE(rows_from_json(nlohmann::json::array()).ok());
}

TEST_CASE("CSV rows quote specs with commas and leave null cells empty", "[eval]") {
  auto rows = sample_rows();
  rows[0].model = "cube:size=3,fit=area";
  rows[1].status = RowStatus::kSkipped;
  rows[1].error = "budget too small, \"really\"";
  const std::string csv = rows_to_csv(rows);
  CHECK(csv.rfind("input,dataset,spec,model,budget,status,error,bytes,payload_bytes,rmse,rmse_sa,ssim,", 0) == 0);
  CHECK(csv.find("\"cube:size=3,fit=area\"") != std::string::npos);
  CHECK(csv.find("\"budget too small, \"\"really\"\"\"") != std::string::npos);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 5);
}

TEST_CASE("baseline: identical rows pass, halved baseline errors fail, tolerance is relative", "[eval]") {
  const auto rows = sample_rows();
  CHECK_FALSE(compare_with_baseline(rows, rows, 0.02).regressed());
  CHECK(compare_with_baseline(rows, rows, 0.0).differences.empty());

  auto halved = rows;
  for (auto& r : halved) r.rmse /= 2;
  const auto c = compare_with_baseline(rows, halved, 0.02);
  CHECK(c.regressed());
  CHECK(c.matched == rows.size());
  REQUIRE(c.differences.size() == rows.size());
  CHECK(c.differences[0].kind == Difference::kWorse);
  CHECK(c.differences[0].detail.find("+100.0%") != std::string::npos);
  // The other way round the sweep is better: reported, no regression.
  const auto better = compare_with_baseline(halved, rows, 0.02);
  CHECK_FALSE(better.regressed());
  CHECK(better.differences[0].kind == Difference::kBetter);

  auto slightly = rows;
  slightly[0].rmse *= 1.015;  // within 2 %
  slightly[1].ssim *= 0.97;   // 3 % lower: worse
  const auto s = compare_with_baseline(slightly, rows, 0.02);
  REQUIRE(s.differences.size() == 1);
  CHECK(s.differences[0].input == rows[1].input);
  CHECK(s.differences[0].budget == 1024);

  auto failed = rows;
  failed[3].status = RowStatus::kFailed;
  failed[3].error = "no memory";
  const auto f = compare_with_baseline(failed, rows, 0.02);
  CHECK(f.regressed());
  CHECK(f.differences[0].kind == Difference::kNoLongerOk);
  // A subset sweep is no regression; new rows neither.
  const std::vector<SweepRow> subset(rows.begin(), rows.begin() + 2);
  const auto sub = compare_with_baseline(subset, rows, 0.02);
  CHECK_FALSE(sub.regressed());
  CHECK(sub.differences.size() == 2);
  CHECK(sub.differences[0].kind == Difference::kMissing);
  CHECK_FALSE(compare_with_baseline(rows, subset, 0.02).regressed());
  // Exact zeros (a lossless row) compare without dividing by zero.
  auto zero = rows;
  zero[0].rmse = 0;
  CHECK_FALSE(compare_with_baseline(zero, zero, 0.02).regressed());
  CHECK(compare_with_baseline(rows, zero, 0.02).regressed());
}
