// The charts of `sphc eval --plot`, from the summary's geometric means (one point per model and
// budget): per data set a row of four panels,
//   RMSE over blob size, SSIM over blob size   (log size axis, log RMSE; survey Fig. 22-25)
//   RMSE over encode time, RMSE over lookup time per direction   (log-log, Pareto front marked)
#pragma once

#include <string>
#include <vector>

#include "eval/summary.h"
#include "eval/svg_plot.h"

namespace sphc::eval {

// Rows of panels for every data set of the summary (only "all" when there is one data set).
Figure sweep_figure(const std::vector<SummaryPoint>& summary, const std::vector<std::string>& specs,
                    const std::string& title);

}  // namespace sphc::eval
