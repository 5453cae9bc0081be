#include "eval/summary.h"

#include <algorithm>
#include <limits>

namespace sphc::eval {
namespace {

SummaryPoint aggregate(const std::vector<const SweepRow*>& rows, const std::string& dataset, const std::string& spec,
                       size_t budget) {
  SummaryPoint p;
  p.dataset = dataset;
  p.spec = spec;
  p.budget = budget;
  std::vector<const SweepRow*> ok;
  for (const SweepRow* r : rows) {
    if (r->status == RowStatus::kOk) ok.push_back(r);
    else if (r->status == RowStatus::kSkipped) ++p.skipped;
    else ++p.failed;
  }
  p.inputs = ok.size();
  auto mean_of = [&](auto field) {
    std::vector<double> values;
    for (const SweepRow* r : ok) values.push_back(field(*r));
    return ok.empty() ? std::numeric_limits<double>::quiet_NaN() : geometric_mean(values);
  };
  p.bytes = mean_of([](const SweepRow& r) { return static_cast<double>(r.bytes); });
  p.payload_bytes = mean_of([](const SweepRow& r) { return static_cast<double>(r.payload_bytes); });
  p.rmse = mean_of([](const SweepRow& r) { return r.rmse; });
  p.rmse_sa = mean_of([](const SweepRow& r) { return r.rmse_sa; });
  p.ssim = mean_of([](const SweepRow& r) { return r.ssim; });
  p.encode_s = mean_of([](const SweepRow& r) { return r.encode_s; });
  p.decode_s = mean_of([](const SweepRow& r) { return r.decode_s; });
  p.lookup_ns = mean_of([](const SweepRow& r) { return r.lookup_ns; });
  p.has_restarts = !ok.empty() && std::all_of(ok.begin(), ok.end(), [](const SweepRow* r) { return r->restarts.has_value(); });
  if (p.has_restarts) {
    p.restart_rmse.min = mean_of([](const SweepRow& r) { return r.restarts->rmse.min; });
    p.restart_rmse.q1 = mean_of([](const SweepRow& r) { return r.restarts->rmse.q1; });
    p.restart_rmse.median = mean_of([](const SweepRow& r) { return r.restarts->rmse.median; });
    p.restart_rmse.q3 = mean_of([](const SweepRow& r) { return r.restarts->rmse.q3; });
    p.restart_rmse.max = mean_of([](const SweepRow& r) { return r.restarts->rmse.max; });
  }
  return p;
}

}  // namespace

std::vector<SummaryPoint> summarize(const std::vector<SweepRow>& rows, const std::vector<std::string>& specs,
                                    const std::vector<size_t>& budgets) {
  std::vector<std::string> datasets;
  for (const SweepRow& r : rows) {
    if (std::find(datasets.begin(), datasets.end(), r.dataset) == datasets.end()) datasets.push_back(r.dataset);
  }
  std::vector<std::string> groups = {kAllDatasets};
  if (datasets.size() > 1) groups.insert(groups.end(), datasets.begin(), datasets.end());
  std::vector<SummaryPoint> points;
  for (const std::string& group : groups) {
    for (const std::string& spec : specs) {
      for (const size_t budget : budgets) {
        std::vector<const SweepRow*> cell;
        for (const SweepRow& r : rows) {
          if (r.spec == spec && r.budget == budget && (group == kAllDatasets || r.dataset == group)) cell.push_back(&r);
        }
        points.push_back(aggregate(cell, group, spec, budget));
      }
    }
  }
  return points;
}

std::vector<std::string> summary_datasets(const std::vector<SummaryPoint>& points) {
  std::vector<std::string> out;
  for (const SummaryPoint& p : points) {
    if (std::find(out.begin(), out.end(), p.dataset) == out.end()) out.push_back(p.dataset);
  }
  return out;
}

}  // namespace sphc::eval
