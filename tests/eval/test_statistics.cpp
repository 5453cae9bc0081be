// Geometric means, quartiles and Pareto fronts of the evaluation, against hand-computed values.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "eval/statistics.h"

using namespace sphc::eval;

TEST_CASE("geometric mean is (prod x)^(1/n), zero absorbs, undefined values give NaN", "[eval]") {
  const std::vector<double> v = {1, 4, 16};
  CHECK(geometric_mean(v) == Approx(4.0).epsilon(1e-14));
  const std::vector<double> tiny(2000, 1e-300);  // the product underflows, the mean does not
  CHECK(geometric_mean(tiny) == Approx(1e-300).epsilon(1e-10));
  const std::vector<double> with_zero = {0.5, 0, 2};
  CHECK(geometric_mean(with_zero) == 0);
  const std::vector<double> negative = {1, -1};
  CHECK(std::isnan(geometric_mean(negative)));
  CHECK(std::isnan(geometric_mean(std::vector<double>{})));
  const std::vector<double> inf = {1, INFINITY};
  CHECK(std::isnan(geometric_mean(inf)));
}

TEST_CASE("five numbers interpolate between order statistics (type 7)", "[eval]") {
  const FiveNumbers odd = five_numbers({5, 1, 4, 2, 3});
  CHECK(odd.min == 1);
  CHECK(odd.q1 == 2);
  CHECK(odd.median == 3);
  CHECK(odd.q3 == 4);
  CHECK(odd.max == 5);
  const FiveNumbers even = five_numbers({4, 3, 2, 1});  // h = 3p: 0.75, 1.5, 2.25
  CHECK(even.q1 == Approx(1.75));
  CHECK(even.median == Approx(2.5));
  CHECK(even.q3 == Approx(3.25));
  const FiveNumbers same = five_numbers({0.3, 0.3, 0.3});
  CHECK(same.min == same.max);
  CHECK(same.median == 0.3);
  CHECK(std::isnan(five_numbers({}).median));
}

TEST_CASE("the Pareto front keeps exactly the points nothing beats in both coordinates", "[eval]") {
  //                       0    1    2    3    4    5
  const std::vector<double> x = {1.0, 2.0, 2.0, 3.0, 0.5, NAN};
  const std::vector<double> y = {5.0, 3.0, 4.0, 3.0, 9.0, 0.1};
  const auto front = pareto_front(x, y);
  // 4 (fastest), 0, 1; 2 is beaten by 1, 3 ties 1 in y but is slower, 5 is not drawable.
  REQUIRE(front == std::vector<size_t>{4, 0, 1});
  // Brute-force check of the definition on a pseudo-random cloud.
  std::vector<double> px, py;
  for (int i = 0; i < 60; ++i) {
    px.push_back(std::fmod(i * 0.6180339887, 1.0));
    py.push_back(std::fmod(i * 0.4142135623 + 0.3, 1.0));
  }
  const auto f = pareto_front(px, py);
  for (size_t i = 0; i < px.size(); ++i) {
    bool dominated = false;
    for (size_t j = 0; j < px.size(); ++j) {
      dominated = dominated || (px[j] <= px[i] && py[j] <= py[i] && (px[j] < px[i] || py[j] < py[i]));
    }
    const bool on_front = std::find(f.begin(), f.end(), i) != f.end();
    CHECK(on_front == !dominated);
  }
}
