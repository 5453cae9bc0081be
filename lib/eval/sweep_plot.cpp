#include "eval/sweep_plot.h"

namespace sphc::eval {
namespace {

std::vector<PlotSeries> series_of(const std::vector<SummaryPoint>& summary, const std::vector<std::string>& specs,
                                  const std::string& dataset, double SummaryPoint::*x, double SummaryPoint::*y) {
  std::vector<PlotSeries> out;
  for (const std::string& spec : specs) {
    PlotSeries s;
    s.label = spec;
    for (const SummaryPoint& p : summary) {
      if (p.dataset != dataset || p.spec != spec || p.inputs == 0) continue;
      s.x.push_back(p.*x);
      s.y.push_back(p.*y);
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

Figure sweep_figure(const std::vector<SummaryPoint>& summary, const std::vector<std::string>& specs,
                    const std::string& title) {
  Figure figure;
  figure.title = title;
  figure.legend = specs;
  figure.columns = 4;
  std::vector<std::string> datasets = summary_datasets(summary);
  if (datasets.size() > 1) datasets.erase(datasets.begin());  // per data set; "all" mixes them
  for (const std::string& dataset : datasets) {
    const std::string prefix = datasets.size() > 1 || dataset != kAllDatasets ? dataset + ": " : "";
    const std::string means = "geometric mean over the inputs";
    Chart rmse;
    rmse.title = prefix + "RMSE over size";
    rmse.x_label = "blob size [bytes]";
    rmse.y_label = "RMSE (" + means + ")";
    rmse.log_x = rmse.log_y = true;
    rmse.series = series_of(summary, specs, dataset, &SummaryPoint::bytes, &SummaryPoint::rmse);
    Chart ssim;
    ssim.title = prefix + "SSIM over size";
    ssim.x_label = "blob size [bytes]";
    ssim.y_label = "SSIM (1 = identical)";
    ssim.log_x = true;
    ssim.series = series_of(summary, specs, dataset, &SummaryPoint::bytes, &SummaryPoint::ssim);
    Chart encode;
    encode.title = prefix + "RMSE over encode time";
    encode.x_label = "encode time [s]";
    encode.y_label = "RMSE";
    encode.log_x = encode.log_y = true;
    encode.pareto_front = true;
    encode.series = series_of(summary, specs, dataset, &SummaryPoint::encode_s, &SummaryPoint::rmse);
    Chart lookup;
    lookup.title = prefix + "RMSE over lookup time";
    lookup.x_label = "lookup time per direction [ns]";
    lookup.y_label = "RMSE";
    lookup.log_x = lookup.log_y = true;
    lookup.pareto_front = true;
    lookup.series = series_of(summary, specs, dataset, &SummaryPoint::lookup_ns, &SummaryPoint::rmse);
    for (Chart* c : {&rmse, &ssim, &encode, &lookup}) figure.charts.push_back(std::move(*c));
  }
  return figure;
}

}  // namespace sphc::eval
