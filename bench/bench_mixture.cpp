// Mixture fitting and lookup speed (survey Sec. 5.6 performance), the quality table of
// docs/mixture.md and the survey's robustness study (Fig. 21).
//   bench_mixture                          Google Benchmark timings (wall and the CPU time of
//                                          all threads, from getrusage)
//   bench_mixture --table [--cap S] [maps...]
//       every fitter on real maps at 256 B and 1 KB: RMSE, SSIM, bytes, wall and CPU time of
//       the fit (metrics not timed);
//       fits whose predecessor on the same map took more than S seconds are skipped
//   bench_mixture --fig21 [--restarts R] [--cube F | --size WxH] [maps...]
//       16 cos lobes: R random-init fits (seeds 0..R-1) of ceres, ceres-interleaved and em,
//       the deterministic srbf, reduce-em and west-em; min/quartiles/median/max RMSE per map
//       and their geometric mean over the maps (the survey's boxplot statistic)
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "../tests/mixture/mixture_test_util.h"
#include "codec/codec.h"
#include "codec/encode.h"
#include "core/point_sets.h"
#include "mixture/restarts.h"
#include "target/target.h"

using namespace sphc;
using namespace sphc::mixture;

namespace {

const std::string kData = std::string(SPHC_SOURCE_DIR) + "/../shared/data/hdr/";

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double wall_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

SphericalImage load_full(const std::string& path) {
  auto loaded = read_spherical_image(path);
  return loaded.ok() ? loaded->image : SphericalImage{};
}

const SphericalImage& big_map() {
  static const SphericalImage img = load_full(kData + "blender-sunrise.exr");  // 1024 x 512
  return img;
}

const char* kKernels[] = {"cos", "vmf"};

// Arguments: lobes, kernel (0 cos, 1 vmf). Counters: CPU seconds of all threads per fit.
void BM_ReduceEmFit(benchmark::State& state) {
  const SphericalImage& img = big_map();
  if (img.empty()) {
    state.SkipWithError("blender-sunrise.exr not found");
    return;
  }
  EncodeOptions eo;
  eo.spec = std::string("mix:kernel=") + kKernels[state.range(1)] + ",lobes=" + std::to_string(state.range(0)) +
            ",fit=reduce-em";
  eo.fit.threads = 2;
  eo.measure = false;
  double cpu = 0;
  for (auto _ : state) {
    const double c0 = process_cpu_seconds();
    auto r = encode_image(img, eo);
    cpu += process_cpu_seconds() - c0;
    benchmark::DoNotOptimize(r.ok());
  }
  state.counters["cpu_s_all_threads"] = cpu / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ReduceEmFit)
    ->Args({16, 0})
    ->Args({64, 0})
    ->Args({16, 1})
    ->Args({64, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

void BM_Lookup(benchmark::State& state) {
  const SphericalImage& img = big_map();
  if (img.empty()) {
    state.SkipWithError("blender-sunrise.exr not found");
    return;
  }
  EncodeOptions eo;
  eo.spec = std::string("mix:kernel=") + kKernels[state.range(1)] + ",lobes=" + std::to_string(state.range(0)) +
            ",fit=reduce-em";
  eo.measure = false;
  eo.fit.threads = 2;
  auto r = encode_image(img, eo);
  const auto dirs = golden_ratio_points(4096);
  float out[3];
  size_t i = 0;
  for (auto _ : state) {
    r->model->eval(dirs[i++ & 4095], out);
    benchmark::DoNotOptimize(out[0]);
  }
}
BENCHMARK(BM_Lookup)->Args({16, 0})->Args({64, 0})->Args({16, 1})->Args({64, 1});

std::vector<std::string> default_maps() {
  return {kData + "pmndrs-sunset.exr", kData + "pmndrs-studio.exr", kData + "blender-forest.exr"};
}

std::string base_name(const std::string& path) { return path.substr(path.find_last_of('/') + 1); }

int table(int argc, char** argv) {
  std::vector<std::string> maps;
  double cap = 1e300;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cap") == 0 && i + 1 < argc) cap = std::atof(argv[++i]);
    else maps.push_back(argv[i]);
  }
  if (maps.empty()) maps = default_maps();
  const char* fitters[] = {"lsq", "ceres", "ceres-interleaved", "em", "reduce-em", "west-em"};
  std::printf("| map | spec | budget | bytes | lobes | RMSE | SSIM | wall s | CPU s |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& path : maps) {
    const SphericalImage img = load_full(path);
    if (img.empty()) continue;
    const std::string name = base_name(path);
    std::map<std::string, double> last_wall;  // by spec: skip 1 KB when 256 B exceeded the cap
    for (size_t budget : {256, 1024}) {
      std::vector<std::string> specs = {"srbf:kernel=cos"};
      for (const char* f : fitters) specs.push_back(std::string("mix:kernel=cos,fit=") + f);
      for (const auto& spec : specs) {
        if (last_wall.count(spec) && last_wall[spec] > cap) {
          std::printf("| %s | %s | %zu | skipped: 256 B took %.0f s > cap |\n", name.c_str(), spec.c_str(), budget,
                      last_wall[spec]);
          continue;
        }
        EncodeOptions eo;
        eo.spec = spec;
        eo.context.budget = budget;
        eo.fit.threads = 2;
        eo.measure = false;  // timed: the fit (and serialization) only; metrics below
        const double w0 = wall_seconds(), c0 = process_cpu_seconds();
        auto r = encode_image(img, eo);
        const double wall = wall_seconds() - w0, cpu = process_cpu_seconds() - c0;
        last_wall[spec] = wall;
        Result<Metrics> m = Status::Invalid("not encoded");
        if (r.ok()) {
          auto decoded = decode_blob(r->blob);
          if (decoded.ok()) m = compare_images(img, render_like(*decoded->model, img, 2), Domain::kSphere, 2);
          else m = decoded.status();
        }
        if (!r.ok() || !m.ok()) {
          const Status& st = !r.ok() ? r.status() : m.status();
          std::printf("| %s | %s | %zu | error: %s |\n", name.c_str(), spec.c_str(), budget, st.message().c_str());
          continue;
        }
        std::printf("| %s | %s | %zu | %zu | %s | %.4f | %.4f | %.2f | %.2f |\n", name.c_str(), spec.c_str(), budget,
                    r->blob.size(), r->model->describe()["lobes"].dump().c_str(), m->rmse, m->ssim, wall, cpu);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}

int fig21(int argc, char** argv) {
  std::vector<std::string> maps;
  // Default: cube faces of 24^2 (the survey's data are cube maps; 6 * 24^2 = the Ceres sample set).
  int restarts = 12, width = 24, height = 0;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--restarts") == 0 && i + 1 < argc) restarts = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--size") == 0 && i + 1 < argc) std::sscanf(argv[++i], "%dx%d", &width, &height);
    else if (std::strcmp(argv[i], "--cube") == 0 && i + 1 < argc) width = std::atoi(argv[++i]), height = 0;
    else maps.push_back(argv[i]);
  }
  if (maps.empty()) maps = default_maps();
  const char* random[] = {"ceres", "ceres-interleaved", "em"};
  const char* fixed[] = {"srbf:kernel=cos,lobes=16", "mix:kernel=cos,lobes=16,fit=reduce-em",
                         "mix:kernel=cos,lobes=16,fit=west-em"};
  if (height > 0) std::printf("Fig. 21: 16 cos lobes, %dx%d equirect (area-averaged), %d restarts\n\n", width, height, restarts);
  else std::printf("Fig. 21: 16 cos lobes, cube %d^2 (area-averaged), %d restarts\n\n", width, restarts);
  std::printf("| map | fitter | min | q1 | median | q3 | max | CPU s per fit |\n|---|---|---|---|---|---|---|---|\n");
  std::map<std::string, std::vector<double>> log_sum;  // fitter -> summed logs of the 5 numbers
  for (const auto& path : maps) {
    auto img = testing::load_small(path, width, height);
    if (!img) continue;
    const std::string name = base_name(path);
    auto row = [&](const std::string& fitter, const RestartStats& s, double cpu) {
      std::printf("| %s | %s | %.4f | %.4f | %.4f | %.4f | %.4f | %.2f |\n", name.c_str(), fitter.c_str(), s.min, s.q1,
                  s.median, s.q3, s.max, cpu);
      std::fflush(stdout);
      auto& acc = log_sum[fitter];
      acc.resize(5, 0.0);
      const double v[5] = {s.min, s.q1, s.median, s.q3, s.max};
      for (int k = 0; k < 5; ++k) acc[k] += std::log(v[k]);
    };
    for (const char* spec : fixed) {
      const double c0 = process_cpu_seconds();
      auto s = fit_restarts(*img, spec, ModelContext{}, 1, 2);
      if (s.ok()) row(spec, *s, process_cpu_seconds() - c0);
    }
    for (const char* f : random) {
      const double c0 = process_cpu_seconds();
      auto s = fit_restarts(*img, std::string("mix:kernel=cos,lobes=16,fit=") + f, ModelContext{}, restarts, 2);
      if (s.ok()) row(f, *s, (process_cpu_seconds() - c0) / restarts);
    }
  }
  std::printf("\nGeometric mean over %zu maps:\n\n| fitter | min | q1 | median | q3 | max |\n|---|---|---|---|---|---|\n",
              maps.size());
  for (const auto& [fitter, acc] : log_sum) {
    std::printf("| %s |", fitter.c_str());
    for (double v : acc) std::printf(" %.4f |", std::exp(v / static_cast<double>(maps.size())));
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--table") == 0) return table(argc, argv);
  if (argc > 1 && std::strcmp(argv[1], "--fig21") == 0) return fig21(argc, argv);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
