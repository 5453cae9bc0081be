// Deterministic parallel loops. Work is cut into chunks whose boundaries depend only on the
// problem size, never on the thread count, and partial results are combined in chunk order:
// the same input gives the same bits with 1 or N threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <thread>
#include <vector>

namespace sphc {

// Number of threads to use for `requested` (0 = hardware concurrency).
inline int resolve_threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

// Calls body(chunk_begin, chunk_end, chunk_index) for consecutive chunks of [0, n).
inline void parallel_chunks(size_t n, size_t chunk, int threads,
                            const std::function<void(size_t, size_t, size_t)>& body) {
  if (n == 0) return;
  chunk = std::max<size_t>(chunk, 1);
  const size_t num_chunks = (n + chunk - 1) / chunk;
  const int workers = std::min<int>(resolve_threads(threads), static_cast<int>(num_chunks));
  auto run_chunk = [&](size_t c) { body(c * chunk, std::min(n, (c + 1) * chunk), c); };
  if (workers <= 1) {
    for (size_t c = 0; c < num_chunks; ++c) run_chunk(c);
    return;
  }
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t c = next++; c < num_chunks; c = next++) run_chunk(c);
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(workers - 1));
  for (int t = 1; t < workers; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

inline size_t chunk_count(size_t n, size_t chunk) { return n == 0 ? 0 : (n + chunk - 1) / chunk; }

// Maps each chunk to a partial T and folds the partials in chunk order.
template <class T, class Map, class Combine>
T parallel_reduce(size_t n, size_t chunk, int threads, T init, Map map, Combine combine) {
  std::vector<T> partial(chunk_count(n, std::max<size_t>(chunk, 1)), init);
  parallel_chunks(n, chunk, threads, [&](size_t b, size_t e, size_t c) { partial[c] = map(b, e); });
  T result = init;
  for (auto& p : partial) result = combine(std::move(result), std::move(p));
  return result;
}

}  // namespace sphc
