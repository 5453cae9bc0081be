// Grid models (issue 3): fit time on a 6 x 1024^2 cube input against a plain pass over the same
// decoded input, and ns per lookup (eval), for every grid model.
//
// The plain pass reads everything a fit reads from the Target — each sample's direction, solid
// angle and all channel values — and accumulates one value per sample and channel (the
// solid-angle-weighted first moment sum w v d), i.e. the cheapest loop any fit over the samples
// must do. BM_Fit times, in every iteration, one plain pass and then one fit, back to back on
// this thread, so both see the same machine load; it reports the fit's wall and CPU time
// (CLOCK_THREAD_CPUTIME_ID) and the ratios fit / plain pass ("x_plain_wall", "x_plain_cpu").
// The target is x_plain <= ~2. Fits run on one thread (FitOptions::threads = 1).
// For scale, each iteration also times an evaluation pass (Model::eval at every sample,
// accumulated like the plain pass: the cost of rendering the model at the input's
// resolution) and reports fit / evaluation pass ("x_eval_cpu").
//
//   bench_grid --benchmark_filter=BM_Fit            fit=area and fit=lsq of every model at 4 KB
//   bench_grid --benchmark_filter=BM_Lookup         ns per eval at 1, 4, 16 KB
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/sphere.h"
#include "image/spherical_image.h"
#include "grid_specs.h"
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
  static const Target t(input(), Domain::kSphere, 2);
  return t;
}

struct Clock {
  double wall, cpu;
  static Clock now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    const double cpu = static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    return {wall, cpu};
  }
  Clock operator-(const Clock& o) const { return {wall - o.wall, cpu - o.cpu}; }
};

double eval_pass(const Target& t, const Model& model) {
  double sum = 0;
  float out[4];
  for (size_t s = 0; s < t.size(); ++s) {
    model.eval(t.direction(s), out);
    sum += t.solid_angle(s) * out[0];
  }
  return sum;
}

double plain_pass(const Target& t) {
  const int c = t.channels();
  double acc[3 * 4] = {};
  for (size_t s = 0; s < t.size(); ++s) {
    const Vec3& d = t.direction(s);
    const double w = t.solid_angle(s);
    const float* v = t.value(s);
    for (int ch = 0; ch < c && ch < 4; ++ch) {
      const double wv = w * v[ch];
      acc[ch * 3 + 0] += wv * d.x;
      acc[ch * 3 + 1] += wv * d.y;
      acc[ch * 3 + 2] += wv * d.z;
    }
  }
  double sum = 0;
  for (double a : acc) sum += a;
  return sum;
}

void BM_PlainPass(benchmark::State& state) {
  const Target& t = target();
  for (auto _ : state) benchmark::DoNotOptimize(plain_pass(t));
  state.counters["samples"] = static_cast<double>(t.size());
}
BENCHMARK(BM_PlainPass)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Fit(benchmark::State& state) {
  const std::string& base = sphere_grid_specs()[static_cast<size_t>(state.range(0))];
  const std::string spec =
      state.range(2) ? base + (base.find(':') == std::string::npos ? ":" : ",") + "fit=lsq" : base;
  ModelContext context;
  context.budget = static_cast<size_t>(state.range(1));
  const Target& t = target();
  Clock plain{0, 0}, fit{0, 0}, eval{0, 0};
  std::string resolved;
  for (auto _ : state) {
    auto model = Registry::instance().create(spec, context);
    if (!model.ok()) {
      state.SkipWithError(model.status().message().c_str());
      return;
    }
    const Clock a = Clock::now();
    benchmark::DoNotOptimize(plain_pass(t));
    const Clock b = Clock::now();
    const bool ok = model.value()->fit(t, {}, nullptr).ok();
    const Clock e = Clock::now();
    if (!ok) {
      state.SkipWithError("fit failed");
      return;
    }
    benchmark::DoNotOptimize(eval_pass(t, *model.value()));
    const Clock f = Clock::now();
    eval = {eval.wall + (f - e).wall, eval.cpu + (f - e).cpu};
    plain = {plain.wall + (b - a).wall, plain.cpu + (b - a).cpu};
    fit = {fit.wall + (e - b).wall, fit.cpu + (e - b).cpu};
    state.SetIterationTime((e - b).wall);
    resolved = model.value()->spec();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["fit_cpu_ms"] = 1e3 * fit.cpu / n;
  state.counters["plain_wall_ms"] = 1e3 * plain.wall / n;
  state.counters["plain_cpu_ms"] = 1e3 * plain.cpu / n;
  state.counters["x_plain_wall"] = fit.wall / plain.wall;
  state.counters["x_plain_cpu"] = fit.cpu / plain.cpu;
  state.counters["eval_cpu_ms"] = 1e3 * eval.cpu / n;
  state.counters["x_eval_cpu"] = fit.cpu / eval.cpu;
  state.SetLabel(resolved);
}
// Arguments: model index, budget, lsq (0 = fit=area, 1 = fit=lsq).
BENCHMARK(BM_Fit)
    ->ArgsProduct({benchmark::CreateDenseRange(0, 13, 1), {4096}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(3);

void BM_Lookup(benchmark::State& state) {
  ModelContext context;
  context.budget = static_cast<size_t>(state.range(1));
  const std::string& spec = sphere_grid_specs()[static_cast<size_t>(state.range(0))];
  auto model = Registry::instance().create(spec, context);
  if (!model.ok()) {
    state.SkipWithError(model.status().message().c_str());
    return;
  }
  // Lookup cost does not depend on the values: fit on a small input.
  static const SphericalImage small = [] {
    SphericalImage im = SphericalImage::cube(64, 3);
    im.fill([](const Vec3& d, float* o) { o[0] = o[1] = o[2] = static_cast<float>(d.x + d.y * d.z); });
    return im;
  }();
  static const Target small_target(small, Domain::kSphere);
  if (!model.value()->fit(small_target, {}, nullptr).ok()) {
    state.SkipWithError("fit failed");
    return;
  }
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
  state.SetLabel(model.value()->spec());
}
BENCHMARK(BM_Lookup)->ArgsProduct({benchmark::CreateDenseRange(0, 13, 1), {1024, 4096, 16384}});

}  // namespace

BENCHMARK_MAIN();
