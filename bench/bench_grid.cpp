// Grid models: fit time on a 6 x 1024^2 synthetic cube input against a plain pass over the same
// samples (one read of every value, weighted by its solid angle), and ns per lookup (eval).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "core/sphere.h"
#include "image/spherical_image.h"
#include "model/registry.h"
#include "target/target.h"

namespace {

using namespace sphc;

const SphericalImage& input() {
  static const SphericalImage image = [] {
    SphericalImage im = SphericalImage::cube(1024, 3);
    im.fill([](const Vec3& d, float* o) {
      o[0] = static_cast<float>(0.5 + 0.5 * d.x);
      o[1] = static_cast<float>(std::exp(8 * (d.z - 1)));
      o[2] = static_cast<float>(d.y * d.y);
    });
    return im;
  }();
  return image;
}

const Target& target() {
  static const Target t(input(), Domain::kSphere);
  return t;
}

const char* const kSpecs[] = {"polar", "polar-ea", "cube", "hemi", "octa", "tetra", "icosa", "healpix", "isocube"};

void BM_PlainPass(benchmark::State& state) {
  const Target& t = target();
  for (auto _ : state) {
    double sum = 0;
    for (size_t s = 0; s < t.size(); ++s) sum += t.solid_angle(s) * t.value(s)[0];
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_PlainPass)->Unit(benchmark::kMillisecond);

void BM_Fit(benchmark::State& state) {
  ModelContext context;
  context.budget = static_cast<size_t>(state.range(1));
  const Target& t = target();
  for (auto _ : state) {
    auto model = Registry::instance().create(kSpecs[state.range(0)], context);
    if (!model.ok()) {
      state.SkipWithError(model.status().message().c_str());
      return;
    }
    benchmark::DoNotOptimize(model.value()->fit(t, {}, nullptr).ok());
  }
  state.SetLabel(kSpecs[state.range(0)]);
}
BENCHMARK(BM_Fit)->ArgsProduct({{0, 1, 2, 3, 4, 5, 6, 7, 8}, {4096}})->Unit(benchmark::kMillisecond);

void BM_Lookup(benchmark::State& state) {
  ModelContext context;
  context.budget = 16384;
  auto model = Registry::instance().create(kSpecs[state.range(0)], context);
  if (!model.ok()) {
    state.SkipWithError(model.status().message().c_str());
    return;
  }
  if (!model.value()->fit(target(), {}, nullptr).ok()) return;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g;
  std::vector<Vec3> dirs(4096);
  for (auto& d : dirs) d = normalize(Vec3(g(rng), g(rng), g(rng)));
  float out[3];
  size_t k = 0;
  for (auto _ : state) {
    model.value()->eval(dirs[k++ & 4095], out);
    benchmark::DoNotOptimize(out[0]);
  }
  state.SetLabel(kSpecs[state.range(0)]);
}
BENCHMARK(BM_Lookup)->DenseRange(0, 8);

}  // namespace

BENCHMARK_MAIN();
