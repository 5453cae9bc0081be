// SH projection, the classic hot path (survey Sec. 4.2): the pieces of `sphc encode -m sh:bands=N`
// timed apart, on a synthetic 4096 x 2048 equirect (the size of scripts/bench_sh_vs_cmgen.sh).
#include <benchmark/benchmark.h>

#include <cmath>

#include "poly/basis.h"
#include "poly/projection.h"
#include "target/target.h"

namespace sphc {
namespace {

const SphericalImage& image() {
  static const SphericalImage img = [] {
    SphericalImage i = SphericalImage::equirect(4096, 2048, 3);
    i.fill([](const Vec3& d, float* out) {
      out[0] = static_cast<float>(1 + d.x);
      out[1] = static_cast<float>(std::exp(3 * d.z));
      out[2] = static_cast<float>(d.y * d.y);
    });
    return i;
  }();
  return img;
}

const Target& target() {
  static const Target t(image(), Domain::kSphere);
  return t;
}

void BM_TargetConstruction(benchmark::State& state) {
  for (auto _ : state) {
    Target t(image(), Domain::kSphere);
    benchmark::DoNotOptimize(t.size());
  }
}
BENCHMARK(BM_TargetConstruction)->Unit(benchmark::kMillisecond);

void BM_ShProjection(benchmark::State& state) {
  const auto basis = make_sh_basis(static_cast<int>(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  const Target& t = target();
  for (auto _ : state) benchmark::DoNotOptimize(project_onto_basis(*basis, t, threads));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(t.size()));
}
BENCHMARK(BM_ShProjection)->Args({3, 1})->Args({3, 2})->Args({8, 2})->Unit(benchmark::kMillisecond);

void BM_ShBasisEval(benchmark::State& state) {
  const auto basis = make_sh_basis(static_cast<int>(state.range(0)));
  std::vector<Vec3> dirs(Basis::kMaxBatch);
  for (size_t k = 0; k < dirs.size(); ++k) dirs[k] = from_spherical(0.05 * k, 0.1 * k);
  std::vector<double> values(basis->size() * Basis::kMaxBatch);
  for (auto _ : state) {
    basis->eval(dirs, values.data(), Basis::kMaxBatch);
    benchmark::DoNotOptimize(values.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(dirs.size()));
}
BENCHMARK(BM_ShBasisEval)->Arg(3)->Arg(16)->Arg(64);

}  // namespace
}  // namespace sphc

BENCHMARK_MAIN();
