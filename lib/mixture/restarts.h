// The survey's robustness study (Fig. 21): a random-init fitter run R times with seeds
// 0..R-1, reporting the spread of the per-pixel RMSE (for `sphc eval --restarts R`).
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "image/spherical_image.h"
#include "model/model.h"

namespace sphc::mixture {

struct RestartStats {
  std::vector<double> rmse;  // by seed
  double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;
};

// Quartiles by linear interpolation between order statistics.
RestartStats restart_statistics(std::vector<double> rmse);

Result<RestartStats> fit_restarts(const SphericalImage& image, const std::string& spec, const ModelContext& context,
                                  int restarts, int threads);

}  // namespace sphc::mixture
