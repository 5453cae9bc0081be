// Wavelet lookup cost per direction (survey Sec. 3.8: O(f + l)), encode time and decode (load)
// time, float (f16, f32) and quantized (q) storage.
// Lookups use a synthetic HDR-like map so the benchmark runs without ../shared/data; the
// encode benchmark uses a real map when present. Encodes run on one thread, so CPU time is the
// encode's whole cost; wall time includes what else runs on the machine.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>

#include "codec/codec.h"
#include "codec/encode.h"
#include "core/point_sets.h"
#include "image/io.h"
#include "model/registry.h"
#include "target/target.h"

namespace sphc {
namespace {

SphericalImage synthetic_sky() {
  SphericalImage image = SphericalImage::equirect(512, 256, 3);
  const Vec3 sun = normalize(Vec3(0.4, -0.2, 0.6));
  image.fill([&](const Vec3& d, float* out) {
    for (int c = 0; c < 3; ++c) out[c] = static_cast<float>(std::exp(500 * (dot(d, sun) - 1)) * 5000 + 0.5 + 0.3 * d.z);
  });
  return image;
}

std::unique_ptr<Model> fitted(const std::string& spec, size_t budget, Precision precision) {
  static const SphericalImage image = synthetic_sky();
  static const Target target(image, Domain::kSphere);
  ModelContext context;
  context.budget = budget;
  context.precision = precision;
  auto model = Registry::instance().create(spec, context);
  if (!model.ok() || !model.value()->fit(target, FitOptions{}, nullptr).ok()) return nullptr;
  return std::move(model.value());
}

void BM_Lookup(benchmark::State& state, const std::string& spec, Precision precision = Precision::kF16) {
  auto model = fitted(spec, static_cast<size_t>(state.range(0)), precision);
  if (!model) {
    state.SkipWithError("fit failed");
    return;
  }
  const auto dirs = golden_ratio_points(4096);
  float out[3];
  size_t i = 0;
  for (auto _ : state) {
    model->eval(dirs[i++ & 4095], out);
    benchmark::DoNotOptimize(out);
  }
  const auto info = model->describe();
  state.counters["levels"] = info.value("levels", 0);
  state.counters["nodes"] = info.value("nodes", 0);
}

const SphericalImage& encode_input() {
  static const SphericalImage image = [] {
    const std::string path = SPHC_SOURCE_DIR "/../shared/data/hdr/blender-sunrise.exr";
    if (std::filesystem::exists(path)) {
      auto loaded = read_spherical_image(path);
      if (loaded.ok()) return std::move(loaded->image);
    }
    return synthetic_sky();
  }();
  return image;
}

void BM_Encode(benchmark::State& state, const std::string& spec, Precision precision = Precision::kF16) {
  const SphericalImage& image = encode_input();
  EncodeOptions options;
  options.spec = spec;
  options.context.budget = static_cast<size_t>(state.range(0));
  options.context.precision = precision;
  options.measure = false;
  for (auto _ : state) {
    auto result = encode_image(image, options);
    if (!result.ok()) {
      state.SkipWithError("encode failed");
      return;
    }
    benchmark::DoNotOptimize(result->blob.data());
  }
  state.counters["pixels"] = static_cast<double>(image.pixel_count());
}

// Loading a blob: decode_blob alone (frame, payload, the model's tables), no rendering.
void BM_Decode(benchmark::State& state, const std::string& spec, Precision precision) {
  EncodeOptions options;
  options.spec = spec;
  options.context.budget = static_cast<size_t>(state.range(0));
  options.context.precision = precision;
  options.measure = false;
  auto encoded = encode_image(encode_input(), options);
  if (!encoded.ok()) {
    state.SkipWithError("encode failed");
    return;
  }
  for (auto _ : state) {
    auto decoded = decode_blob(encoded->blob);
    if (!decoded.ok()) {
      state.SkipWithError("decode failed");
      return;
    }
    benchmark::DoNotOptimize(decoded->model.get());
  }
  state.counters["nodes"] = encoded->model->describe().value("nodes", 0);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Lookup, haar, std::string("haar"))->Arg(4096)->Arg(16384);
BENCHMARK_CAPTURE(BM_Lookup, linear_lift, std::string("wavelet-linear:lift=1"))->Arg(4096)->Arg(16384);
BENCHMARK_CAPTURE(BM_Lookup, linear_nolift, std::string("wavelet-linear:lift=0"))->Arg(16384);
// O(f + l): complete trees (a 1 MB budget keeps every node) of l = 1..5 levels.
BENCHMARK_CAPTURE(BM_Lookup, haar_levels1, std::string("haar:levels=1"))->Arg(1 << 20);
BENCHMARK_CAPTURE(BM_Lookup, haar_levels3, std::string("haar:levels=3"))->Arg(1 << 20);
BENCHMARK_CAPTURE(BM_Lookup, haar_levels5, std::string("haar:levels=5"))->Arg(1 << 20);
BENCHMARK_CAPTURE(BM_Lookup, linear_levels1, std::string("wavelet-linear:levels=1"))->Arg(1 << 20);
BENCHMARK_CAPTURE(BM_Lookup, linear_levels3, std::string("wavelet-linear:levels=3"))->Arg(1 << 20);
BENCHMARK_CAPTURE(BM_Lookup, linear_levels5, std::string("wavelet-linear:levels=5"))->Arg(1 << 20);
BENCHMARK_CAPTURE(BM_Lookup, wavelet2d_cube_cdf97, std::string("wavelet2d:map=cube,basis=cdf97"))->Arg(16384);
BENCHMARK_CAPTURE(BM_Lookup, wavelet2d_octa_cdf97, std::string("wavelet2d:map=octa,basis=cdf97"))->Arg(16384);
BENCHMARK_CAPTURE(BM_Lookup, wavelet2d_healpix_cdf97, std::string("wavelet2d:map=healpix,basis=cdf97"))->Arg(16384);
BENCHMARK_CAPTURE(BM_Lookup, cube, std::string("cube"))->Arg(16384);
BENCHMARK_CAPTURE(BM_Lookup, haar_q, std::string("haar"), Precision::kQuantized)->Arg(4096);
BENCHMARK_CAPTURE(BM_Lookup, linear_lift_q, std::string("wavelet-linear:lift=1"), Precision::kQuantized)->Arg(4096);
BENCHMARK_CAPTURE(BM_Encode, haar, std::string("haar"))->Arg(8192)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_Encode, haar_q, std::string("haar"), Precision::kQuantized)->Arg(4096)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_Encode, linear_lift_q, std::string("wavelet-linear:lift=1"), Precision::kQuantized)->Arg(4096)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_Decode, haar_f32, std::string("haar"), Precision::kF32)->Arg(8192)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Decode, haar_q, std::string("haar"), Precision::kQuantized)->Arg(4096)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Decode, linear_lift_f32, std::string("wavelet-linear:lift=1"), Precision::kF32)->Arg(8192)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Decode, linear_lift_q, std::string("wavelet-linear:lift=1"), Precision::kQuantized)->Arg(4096)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Encode, linear_lift, std::string("wavelet-linear:lift=1"))->Arg(8192)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_Encode, linear_nolift, std::string("wavelet-linear:lift=0"))->Arg(8192)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_Encode, wavelet2d_cube_cdf97, std::string("wavelet2d:map=cube,basis=cdf97"))->Arg(8192)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_Encode, wavelet2d_octa_cdf97, std::string("wavelet2d:map=octa,basis=cdf97"))->Arg(8192)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_Encode, wavelet2d_healpix_cdf97, std::string("wavelet2d:map=healpix,basis=cdf97"))->Arg(8192)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_Encode, cube, std::string("cube"))->Arg(8192)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace sphc

BENCHMARK_MAIN();
