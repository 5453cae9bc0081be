#include "eval/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace sphc::eval {

double geometric_mean(std::span<const double> values) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (values.empty()) return nan;
  double log_sum = 0;
  bool has_zero = false;
  for (const double v : values) {
    if (!std::isfinite(v) || v < 0) return nan;
    if (v == 0) has_zero = true;
    else log_sum += std::log(v);
  }
  if (has_zero) return 0;
  return std::exp(log_sum / static_cast<double>(values.size()));
}

FiveNumbers five_numbers(std::vector<double> values) {
  if (values.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan, nan, nan, nan};
  }
  std::sort(values.begin(), values.end());
  auto quantile = [&](double p) {
    const double h = static_cast<double>(values.size() - 1) * p;
    const size_t lo = static_cast<size_t>(std::floor(h)), hi = static_cast<size_t>(std::ceil(h));
    return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  return {values.front(), quantile(0.25), quantile(0.5), quantile(0.75), values.back()};
}

std::vector<size_t> pareto_front(std::span<const double> x, std::span<const double> y) {
  std::vector<size_t> order;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) order.push_back(i);
  }
  // Sweep by increasing x (ties: increasing y, then index); a point is on the front when its y
  // is strictly below every y seen before it.
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return x[a] != x[b] ? x[a] < x[b] : y[a] < y[b];
  });
  std::vector<size_t> front;
  double best_y = std::numeric_limits<double>::infinity();
  for (const size_t i : order) {
    if (y[i] < best_y) {
      front.push_back(i);
      best_y = y[i];
    }
  }
  return front;
}

}  // namespace sphc::eval
