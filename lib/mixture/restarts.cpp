#include "mixture/restarts.h"

#include <algorithm>

#include "codec/encode.h"

namespace sphc::mixture {

RestartStats restart_statistics(std::vector<double> rmse) {
  RestartStats s;
  s.rmse = rmse;
  if (rmse.empty()) return s;
  std::sort(rmse.begin(), rmse.end());
  auto q = [&](double f) {
    const double pos = f * (rmse.size() - 1);
    const size_t lo = static_cast<size_t>(pos);
    const size_t hi = std::min(lo + 1, rmse.size() - 1);
    return rmse[lo] + (pos - lo) * (rmse[hi] - rmse[lo]);
  };
  s.min = rmse.front(), s.q1 = q(0.25), s.median = q(0.5), s.q3 = q(0.75), s.max = rmse.back();
  return s;
}

Result<RestartStats> fit_restarts(const SphericalImage& image, const std::string& spec, const ModelContext& context,
                                  int restarts, int threads) {
  if (restarts < 1) return Status::Invalid("restarts = " + std::to_string(restarts) + ". Violated constraint: restarts >= 1");
  std::vector<double> rmse;
  for (int r = 0; r < restarts; ++r) {
    EncodeOptions eo;
    eo.spec = spec;
    eo.context = context;
    eo.fit.seed = static_cast<uint64_t>(r);
    eo.fit.threads = threads;
    auto result = encode_image(image, eo);
    if (!result.ok()) return result.status().WithContext("restart " + std::to_string(r));
    rmse.push_back(result->metrics.rmse);
  }
  return restart_statistics(std::move(rmse));
}

}  // namespace sphc::mixture
