// The default metrics of `sphc encode` (compare_images: rmse, rmse_sa, the spherical SSIM) on a
// 4096 x 2048 equirect and a 6 x 1024^2 cube, three channels; the lookups alone; and the atan2
// of the SSIM's equirect lookups near the poles against libm's.
//
// BM_Metrics reports wall time per call and the process CPU time (CLOCK_PROCESS_CPUTIME_ID: all
// threads) as "cpu_s", with "ns_per_lookup" = CPU time / (pixels * 32 SSIM directions).
//
//   bench_metrics --benchmark_filter=BM_Metrics      equirect and cube, 1 and 2 threads
//   bench_metrics --benchmark_filter=BM_Lookups      the lookups' geometry alone, 1 thread
//   bench_metrics --benchmark_filter=BM_Atan2        ns per atan2, rational_atan2 and std::atan2
#include <benchmark/benchmark.h>

#include <time.h>

#include <cmath>
#include <random>
#include <vector>

#include "image/spherical_image.h"
#include "metrics/pixel_cones.h"
#include "metrics/metrics.h"
#include "metrics/rational_atan2.h"

namespace {

using namespace sphc;

// Smooth content plus texture at the scale of the SSIM window (a few pixels at these sizes).
void fill_structured(SphericalImage& im) {
  im.fill([](const Vec3& d, float* o) {
    const double texture = std::sin(900 * d.x) * std::sin(700 * d.y + 300 * d.z);
    o[0] = static_cast<float>(0.5 + 0.4 * d.x + 0.1 * texture);
    o[1] = static_cast<float>(std::exp(8 * (d.z - 1)) + 0.05 * texture);
    o[2] = static_cast<float>(d.y * d.y);
  });
}

// A decoded-blob stand-in: the reference with deterministic noise.
SphericalImage perturbed(const SphericalImage& reference) {
  SphericalImage im = reference;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);
  for (float& v : im.data()) v += u(rng);
  return im;
}

struct Pair {
  SphericalImage reference, test;
};

const Pair& images(int geometry) {
  static const Pair equirect = [] {
    Pair p{SphericalImage::equirect(4096, 2048, 3), {}};
    fill_structured(p.reference);
    p.test = perturbed(p.reference);
    return p;
  }();
  static const Pair cube = [] {
    Pair p{SphericalImage::cube(1024, 3), {}};
    fill_structured(p.reference);
    p.test = perturbed(p.reference);
    return p;
  }();
  return geometry == 0 ? equirect : cube;
}

double process_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void BM_Metrics(benchmark::State& state) {
  const Pair& p = images(static_cast<int>(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  double cpu = 0, ssim = 0;
  for (auto _ : state) {
    const double start = process_cpu_seconds();
    auto m = compare_images(p.reference, p.test, Domain::kSphere, threads);
    cpu += process_cpu_seconds() - start;
    if (!m.ok()) {
      state.SkipWithError(m.status().message().c_str());
      return;
    }
    ssim = m->ssim;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["cpu_s"] = cpu / n;
  state.counters["ns_per_lookup"] = 1e9 * cpu / n / (static_cast<double>(p.reference.pixel_count()) * 32);
  state.counters["ssim"] = ssim;
  state.SetLabel(state.range(0) == 0 ? "equirect 4096x2048" : "cube 6x1024^2");
}
// Arguments: geometry (0 = equirect, 1 = cube), threads.
BENCHMARK(BM_Metrics)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// The SSIM's lookups alone (PixelCones: centres, frames, inverse mappings, taps) at every pixel:
// the part of BM_Metrics that is geometry, not sampling the images and the statistics.
void BM_Lookups(benchmark::State& state) {
  const Pair& p = images(static_cast<int>(state.range(0)));
  const PixelCones cone(p.reference, ssim_pattern({}).directions);
  PixelCones::Lookups lookups = cone.lookups();
  double cpu = 0;
  for (auto _ : state) {
    const double start = process_cpu_seconds();
    uint64_t taps = 0;
    for (size_t px = 0; px < p.reference.pixel_count(); ++px) {
      cone.around(px, cone.centre(px), lookups);
      taps += static_cast<uint64_t>(lookups.counts[0]) + lookups.taps[0].index;
    }
    benchmark::DoNotOptimize(taps);
    cpu += process_cpu_seconds() - start;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["cpu_s"] = cpu / n;
  state.counters["ns_per_lookup"] = 1e9 * cpu / n / (static_cast<double>(p.reference.pixel_count()) * 32);
  state.SetLabel(state.range(0) == 0 ? "equirect 4096x2048" : "cube 6x1024^2");
}
BENCHMARK(BM_Lookups)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// Unit vectors as the SSIM's lookups see them: (y, x) and (sqrt(x^2 + y^2), z) pairs.
const std::vector<double>& atan2_arguments() {
  static const std::vector<double> args = [] {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g;
    std::vector<double> a;
    for (int i = 0; i < 4096; ++i) {
      const Vec3 d = normalize(Vec3(g(rng), g(rng), g(rng)));
      a.insert(a.end(), {d.y, d.x, std::hypot(d.x, d.y), d.z});
    }
    return a;
  }();
  return args;
}

template <double (*F)(double, double)>
void BM_Atan2(benchmark::State& state) {
  const std::vector<double>& a = atan2_arguments();
  for (auto _ : state) {
    double sum = 0;
    for (size_t i = 0; i < a.size(); i += 2) sum += F(a[i], a[i + 1]);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(a.size() / 2));
}
double libm_atan2(double y, double x) { return std::atan2(y, x); }
BENCHMARK(BM_Atan2<rational_atan2>)->Name("BM_Atan2/rational");
BENCHMARK(BM_Atan2<libm_atan2>)->Name("BM_Atan2/libm");

}  // namespace

BENCHMARK_MAIN();
