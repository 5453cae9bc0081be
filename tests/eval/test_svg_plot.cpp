// The SVG charts parse as XML and carry axes, labels, a legend and one curve per model.
#include <catch2/catch.hpp>

#include "eval/summary.h"
#include "eval/svg_plot.h"
#include "eval/sweep_plot.h"
#include "eval/svg_check.h"

using namespace sphc::eval;
using sphc::test::parse_svg;

namespace {

SweepRow row(const std::string& dataset, const std::string& spec, size_t budget, double rmse, double seconds) {
  SweepRow r;
  r.input = dataset + "/x";
  r.dataset = dataset;
  r.spec = spec;
  r.budget = budget;
  r.status = RowStatus::kOk;
  r.bytes = budget - 10;
  r.rmse = rmse;
  r.ssim = 1 - rmse;
  r.encode_s = seconds;
  r.lookup_ns = 100 * seconds;
  return r;
}

}  // namespace

TEST_CASE("sweep plots: four charts per data set, one curve per model, Pareto fronts", "[eval]") {
  std::vector<SweepRow> rows;
  for (const char* ds : {"hdr", "ndf"}) {
    rows.push_back(row(ds, "cube", 256, 0.2, 0.01));
    rows.push_back(row(ds, "cube", 4096, 0.05, 0.02));
    rows.push_back(row(ds, "mix:kernel=vmf,lobes=4", 256, 0.1, 1.0));
    rows.push_back(row(ds, "mix:kernel=vmf,lobes=4", 4096, 0.01, 3.0));
  }
  const std::vector<std::string> specs = {"cube", "mix:kernel=vmf,lobes=4"};
  const auto svg = render_svg(sweep_figure(summarize(rows, specs, {256, 4096}), specs, "a <title> & more"));
  const auto c = parse_svg(svg);
  INFO(c.parse_error);
  REQUIRE(c.parsed);
  CHECK(c.charts == 8);
  CHECK(c.curves == 8 * 2);
  CHECK(c.pareto_fronts == 4);
  CHECK(c.axis_labels == 16);
  CHECK(c.legend_entries >= 3);  // heading + two models (+ the Pareto entry)
  for (const char* text : {"blob size [bytes]", "encode time [s]", "lookup time per direction [ns]", "SSIM",
                           "mix:kernel=vmf,lobes=4", "hdr: RMSE over size", "ndf: RMSE over lookup time",
                           "a <title> & more", "Pareto front"}) {
    INFO(text);
    CHECK(c.text.find(text) != std::string::npos);
  }
}

TEST_CASE("charts survive empty, constant and non-positive data", "[eval]") {
  Figure f;
  f.legend = {"a", "b"};
  Chart empty;
  empty.log_x = empty.log_y = true;
  empty.series = {{"a", {}, {}}};
  Chart flat;
  flat.log_x = true;
  flat.log_y = true;
  flat.series = {{"a", {100, 200}, {0.5, 0.5}}, {"b", {100, 200}, {0, -1}}};
  flat.pareto_front = true;
  f.charts = {empty, flat};
  const std::string svg = render_svg(f);
  const auto c = parse_svg(svg);
  REQUIRE(c.parsed);
  CHECK(c.charts == 2);
  CHECK(c.text.find("no data") != std::string::npos);
  CHECK(c.text.find("2 points not drawable") != std::string::npos);
  CHECK(svg.find("nan") == std::string::npos);
  CHECK(svg.find("inf") == std::string::npos);
}
