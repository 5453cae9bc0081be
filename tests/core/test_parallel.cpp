// core/parallel.h: results do not depend on the thread count, bit for bit.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/parallel.h"

using namespace sphc;

TEST_CASE("parallel_reduce gives bitwise identical sums for 1, 2 and 4 threads", "[core]") {
  // Terms of wildly different magnitudes: any change in summation order changes the bits.
  const size_t n = 200003;
  std::vector<double> terms(n);
  for (size_t i = 0; i < n; ++i) terms[i] = std::sin(0.37 * i) * std::pow(10.0, static_cast<double>(i % 17) - 8);
  auto sum_with = [&](int threads, size_t chunk) {
    return parallel_reduce(
        n, chunk, threads, 0.0,
        [&](size_t b, size_t e) {
          double s = 0;
          for (size_t i = b; i < e; ++i) s += terms[i];
          return s;
        },
        [](double a, double b) { return a + b; });
  };
  for (size_t chunk : {size_t{1000}, size_t{4096}, size_t{65536}}) {
    const double one = sum_with(1, chunk);
    for (int threads : {2, 4, 0}) {
      const double many = sum_with(threads, chunk);
      CHECK(std::memcmp(&one, &many, sizeof(double)) == 0);
    }
  }
  // The chunking matters (so the test above is not vacuous): another chunk size, other bits.
  CHECK(sum_with(1, 1000) != sum_with(1, 4097));
}

TEST_CASE("parallel_reduce folds partials in chunk order", "[core]") {
  // A non-commutative combine (concatenation) shows the order directly.
  for (int threads : {1, 2, 4}) {
    const auto order = parallel_reduce(
        10, 3, threads, std::vector<size_t>{},
        [](size_t b, size_t e) { return std::vector<size_t>{b, e}; },
        [](std::vector<size_t> a, const std::vector<size_t>& b) {
          a.insert(a.end(), b.begin(), b.end());
          return a;
        });
    CHECK(order == std::vector<size_t>{0, 3, 3, 6, 6, 9, 9, 10});
  }
}

TEST_CASE("parallel_chunks covers 0 to n exactly once, also for n = 0 and chunk = 0", "[core]") {
  for (int threads : {1, 2, 4}) {
    // Catch2 is not thread-safe: record in the workers, check afterwards.
    std::vector<int> hits(1001, 0);
    std::vector<size_t> starts(chunk_count(1001, 64), 0);
    parallel_chunks(1001, 64, threads, [&](size_t b, size_t e, size_t c) {
      starts[c] = b;
      for (size_t i = b; i < e; ++i) ++hits[i];
    });
    for (int h : hits) REQUIRE(h == 1);
    for (size_t c = 0; c < starts.size(); ++c) CHECK(starts[c] == c * 64);
    int calls = 0;
    parallel_chunks(0, 64, threads, [&](size_t, size_t, size_t) { ++calls; });
    CHECK(calls == 0);
    std::vector<int> one(5, 0);
    parallel_chunks(5, 0, threads, [&](size_t b, size_t e, size_t) {
      for (size_t i = b; i < e; ++i) ++one[i];
    });
    CHECK(one == std::vector<int>(5, 1));
  }
  CHECK(resolve_threads(3) == 3);
  CHECK(resolve_threads(0) >= 1);
}
