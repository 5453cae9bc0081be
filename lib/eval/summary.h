// The survey's aggregate (Sec. 6.1): the errors of each model and size, averaged over the maps of
// a data set with the geometric mean (prod x_i)^(1/n).
#pragma once

#include <string>
#include <vector>

#include "eval/sweep.h"

namespace sphc::eval {

inline constexpr const char* kAllDatasets = "all";

// One point of a curve: a requested spec at one budget, over the ok rows of one data set.
// Every value is the geometric mean over those rows (bytes too: sizes may differ with the
// channel count). rmse_min..rmse_max are the geometric means of the restart statistics.
struct SummaryPoint {
  std::string dataset;  // kAllDatasets or a SweepRow::dataset
  std::string spec;
  size_t budget = 0;
  size_t inputs = 0;          // ok rows averaged
  size_t skipped = 0, failed = 0;
  double bytes = 0, payload_bytes = 0;
  double rmse = 0, rmse_sa = 0, ssim = 0;
  double encode_s = 0, decode_s = 0, lookup_ns = 0;
  bool has_restarts = false;
  FiveNumbers restart_rmse;
};

// Points for "all" inputs, then, when the rows come from more than one data set, per data set
// (in order of first appearance); within each, spec-major then budget in the order given.
// A (data set, spec, budget) without any ok row is still listed, with inputs = 0 and NaN values.
std::vector<SummaryPoint> summarize(const std::vector<SweepRow>& rows, const std::vector<std::string>& specs,
                                    const std::vector<size_t>& budgets);

// The data sets of a summary, "all" first.
std::vector<std::string> summary_datasets(const std::vector<SummaryPoint>& points);

}  // namespace sphc::eval
