// Small statistics of the evaluation: the survey's geometric mean (Sec. 6.1), quartiles of
// restart series (Fig. 21) and the Pareto front of a speed/accuracy trade-off.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace sphc::eval {

// (prod x_i)^(1/n), computed as exp(mean log x_i) so that long series do not overflow.
// A zero value makes the mean zero (the limit); an empty series or a negative or non-finite
// value gives NaN (a geometric mean is undefined there).
double geometric_mean(std::span<const double> values);

// Minimum, quartiles, median and maximum with linear interpolation between order statistics
// (the "type 7" quantile of R and numpy's default): q(p) = x[floor(h)] + frac(h) (x[ceil(h)] -
// x[floor(h)]), h = (n - 1) p. An empty series gives all NaN.
struct FiveNumbers {
  double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;
};
FiveNumbers five_numbers(std::vector<double> values);

// Indices of the points not dominated in (x, y), both to be minimized: no other point has
// x' <= x and y' <= y with one of them strictly smaller. Sorted by increasing x. Points with a
// non-finite coordinate are ignored; of exact duplicates the first is kept.
std::vector<size_t> pareto_front(std::span<const double> x, std::span<const double> y);

}  // namespace sphc::eval
