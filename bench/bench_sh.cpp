// SH projection, the classic hot path (survey Sec. 4.2): the pieces of `sphc encode -m sh:bands=N`
// timed apart, on a synthetic 4096 x 2048 equirect (the size of scripts/bench_sh_vs_cmgen.sh).
// Under load, compare the 1-thread CPU figures (wall time counts the other processes).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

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

// The same functions without the separable shortcut: projection takes the per-texel path
// (every basis function at every texel), the path of cube maps and non-separable bases.
class PerTexel final : public Basis {
 public:
  explicit PerTexel(std::unique_ptr<Basis> b) : b_(std::move(b)) {}
  int bands() const override { return b_->bands(); }
  size_t size() const override { return b_->size(); }
  int band(size_t i) const override { return b_->band(i); }
  Domain domain() const override { return b_->domain(); }
  bool orthonormal() const override { return b_->orthonormal(); }
  void eval(std::span<const Vec3> dirs, double* values, size_t stride) const override {
    b_->eval(dirs, values, stride);
  }

 private:
  std::unique_ptr<Basis> b_;
};

// Construction only: on the sphere the per-texel geometry waits for its first use.
void BM_TargetConstruction(benchmark::State& state) {
  for (auto _ : state) {
    Target t(image(), Domain::kSphere);
    benchmark::DoNotOptimize(t.size());
  }
}
BENCHMARK(BM_TargetConstruction)->Unit(benchmark::kMillisecond);

// The per-texel directions and solid angles, which fits other than row projections use.
void BM_TargetSamples(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    Target t(image(), Domain::kSphere, threads);
    benchmark::DoNotOptimize(t.direction(0));
  }
}
BENCHMARK(BM_TargetSamples)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Rows (equirect, separable SH): what `sphc encode -m sh` runs. Real time: the work of all
// threads counts, the process CPU time is in the items rate of the 1-thread runs.
void BM_ShProjection(benchmark::State& state) {
  const auto basis = make_sh_basis(static_cast<int>(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  const Target& t = target();
  for (auto _ : state) benchmark::DoNotOptimize(project_onto_basis(*basis, t, threads));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(t.size()));
}
BENCHMARK(BM_ShProjection)->Args({3, 1})->Args({3, 2})->Args({9, 1})->Args({9, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ShProjectionPerTexel(benchmark::State& state) {
  const PerTexel basis(make_sh_basis(static_cast<int>(state.range(0))));
  const int threads = static_cast<int>(state.range(1));
  const Target& t = target();
  t.direction(0);  // the per-texel geometry, built once outside the timing
  for (auto _ : state) benchmark::DoNotOptimize(project_onto_basis(basis, t, threads));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(t.size()));
}
BENCHMARK(BM_ShProjectionPerTexel)->Args({3, 1})->Args({9, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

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
