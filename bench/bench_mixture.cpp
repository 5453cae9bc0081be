// Mixture fitting and lookup speed (survey Sec. 5.6 performance), and the quality table of
// docs/mixture.md: every fitter on real maps at 256 B and 1 KB (RMSE, SSIM, bytes, time).
//   bench_mixture                        Google Benchmark timings
//   bench_mixture --table [maps...]      the table (default: three maps of ../shared/data)
#include <benchmark/benchmark.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "codec/encode.h"
#include "core/point_sets.h"
#include "target/target.h"

using namespace sphc;

namespace {

SphericalImage load(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return {};
  const auto& spec = in->spec();
  SphericalImage img = SphericalImage::equirect(spec.width, spec.height, 3);
  std::vector<float> buf(size_t(spec.width) * spec.height * spec.nchannels);
  in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf.data());
  for (size_t p = 0; p < img.pixel_count(); ++p) {
    for (int c = 0; c < 3; ++c) img.pixel(p)[c] = buf[p * spec.nchannels + std::min(c, spec.nchannels - 1)];
  }
  return img;
}

const std::string kData = std::string(SPHC_SOURCE_DIR) + "/../shared/data/hdr/";

const SphericalImage& big_map() {
  static const SphericalImage img = load(kData + "blender-sunrise.exr");  // 1024 x 512
  return img;
}

void BM_ReduceEmFit(benchmark::State& state) {
  const SphericalImage& img = big_map();
  EncodeOptions eo;
  eo.spec = "mix:kernel=vmf,lobes=" + std::to_string(state.range(0)) + ",fit=reduce-em";
  eo.fit.threads = 2;
  eo.measure = false;
  for (auto _ : state) {
    auto r = encode_image(img, eo);
    benchmark::DoNotOptimize(r.ok());
  }
}
BENCHMARK(BM_ReduceEmFit)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_Lookup(benchmark::State& state) {
  const SphericalImage& img = big_map();
  EncodeOptions eo;
  eo.spec = "mix:kernel=vmf,lobes=" + std::to_string(state.range(0)) + ",fit=reduce-em";
  eo.measure = false;
  auto r = encode_image(img, eo);
  const auto dirs = golden_ratio_points(4096);
  float out[3];
  size_t i = 0;
  for (auto _ : state) {
    r->model->eval(dirs[i++ & 4095], out);
    benchmark::DoNotOptimize(out[0]);
  }
}
BENCHMARK(BM_Lookup)->Arg(16)->Arg(64);

int table(int argc, char** argv) {
  std::vector<std::string> maps;
  for (int i = 2; i < argc; ++i) maps.push_back(argv[i]);
  if (maps.empty()) maps = {kData + "pmndrs-sunset.exr", kData + "pmndrs-studio.exr", kData + "blender-forest.exr"};
  const char* fitters[] = {"lsq", "ceres", "ceres-interleaved", "em", "reduce-em", "west-em"};
  std::printf("| map | spec | budget | bytes | lobes | RMSE | SSIM | time s |\n|---|---|---|---|---|---|---|---|\n");
  for (const auto& path : maps) {
    const SphericalImage img = load(path);
    if (img.empty()) continue;
    const std::string name = path.substr(path.find_last_of('/') + 1);
    for (size_t budget : {256, 1024}) {
      std::vector<std::string> specs = {"srbf:kernel=cos"};
      for (const char* f : fitters) specs.push_back(std::string("mix:kernel=cos,fit=") + f);
      for (const auto& spec : specs) {
        EncodeOptions eo;
        eo.spec = spec;
        eo.context.budget = budget;
        eo.fit.threads = 2;
        auto r = encode_image(img, eo);
        if (!r.ok()) {
          std::printf("| %s | %s | %zu | error: %s |\n", name.c_str(), spec.c_str(), budget, r.status().message().c_str());
          continue;
        }
        std::printf("| %s | %s | %zu | %zu | %s | %.4f | %.4f | %.2f |\n", name.c_str(), spec.c_str(), budget, r->blob.size(),
                    r->model->describe()["lobes"].dump().c_str(), r->metrics.rmse, r->metrics.ssim, r->encode_seconds);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--table") == 0) return table(argc, argv);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
