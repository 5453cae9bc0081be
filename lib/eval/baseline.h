// The scripted CI comparison of `sphc eval --baseline`: rows of a sweep against an earlier
// sweep's rows, matched by (input, requested spec, budget).
//
// A row is worse when, relative to the baseline value,
//   rmse_new > rmse_old * (1 + tolerance)            (plus 1e-12 absolute slack for exact zeros)
//   ssim_new < ssim_old - tolerance * |ssim_old|
// A regression is a worse row or a row that was ok and no longer is (its error is unbounded).
// Better rows (beyond the tolerance the other way), rows new to the sweep, baseline rows the
// sweep did not run (a subset sweep is legitimate) and rows that were not ok in the baseline
// are reported but are no regression.
#pragma once

#include <string>
#include <vector>

#include "eval/sweep.h"

namespace sphc::eval {

enum class Difference { kWorse, kNoLongerOk, kMissing, kBetter, kNew, kNowOk };
const char* to_string(Difference d);  // "worse", "no longer ok", "missing", "better", "new", "now ok"
bool is_regression(Difference d);

struct RowDifference {
  Difference kind;
  std::string input, spec;
  size_t budget = 0;
  double rmse_old = 0, rmse_new = 0, ssim_old = 0, ssim_new = 0;
  std::string detail;  // one line a person can read
};

struct BaselineComparison {
  size_t matched = 0;  // rows present in both
  std::vector<RowDifference> differences;  // in the sweep's row order, then missing rows
  bool regressed() const;
};

BaselineComparison compare_with_baseline(const std::vector<SweepRow>& current, const std::vector<SweepRow>& baseline,
                                         double tolerance);

}  // namespace sphc::eval
