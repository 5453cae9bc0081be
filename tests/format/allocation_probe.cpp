#include "format/allocation_probe.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {

std::atomic<bool> g_armed{false};
std::atomic<size_t> g_largest{0};
std::atomic<size_t> g_total{0};

void record(size_t n) {
  if (!g_armed.load(std::memory_order_relaxed)) return;
  g_total.fetch_add(n, std::memory_order_relaxed);
  size_t seen = g_largest.load(std::memory_order_relaxed);
  while (n > seen && !g_largest.compare_exchange_weak(seen, n, std::memory_order_relaxed)) {
  }
}

}  // namespace

// Only the two basic forms are replaced: the array, sized and nothrow forms of the standard
// library forward to them, and the aligned forms keep their own matching pair.
void* operator new(size_t n) {
  record(n);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

namespace sphc::test {

AllocationProbe::AllocationProbe() {
  g_largest = 0;
  g_total = 0;
  g_armed = true;
}
AllocationProbe::~AllocationProbe() { g_armed = false; }
size_t AllocationProbe::largest() const { return g_largest.load(); }
size_t AllocationProbe::total() const { return g_total.load(); }

}  // namespace sphc::test
