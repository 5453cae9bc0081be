// Real HDR maps (../shared/data/hdr): wavelets against the grid models at 4-16 KB.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>

#include "codec/codec.h"
#include "codec/encode.h"
#include <cmath>
#include "image/io.h"

namespace sphc {
namespace {

const std::string kData = SPHC_SOURCE_DIR "/../shared/data/hdr";

Metrics encode_metrics(const SphericalImage& image, const std::string& spec, size_t budget) {
  EncodeOptions options;
  options.spec = spec;
  options.context.budget = budget;
  options.context.precision = Precision::kF16;
  options.fit.threads = 2;
  auto result = encode_image(image, options);
  INFO(spec << ": " << (result.ok() ? "" : result.status().message()));
  REQUIRE(result.ok());
  CHECK(result->blob.size() <= budget);
  return result->metrics;
}

const std::vector<std::string> kGrids = {"cube", "octa", "healpix"};
const std::vector<std::string> kWavelets = {"haar", "wavelet-linear:lift=1", "wavelet-linear:lift=0",
                                            "wavelet2d:map=cube,basis=cdf97", "wavelet2d:map=octa,basis=cdf97",
                                            "wavelet2d:map=healpix,basis=cdf97", "wavelet2d:map=cube,basis=haar"};

}  // namespace

TEST_CASE("wavelets beat the grids in RMSE on a real HDR map at 8 KB", "[wavelet][data]") {
  const std::string path = kData + "/blender-sunrise.exr";
  if (!std::filesystem::exists(path)) {
    WARN("skipped: ../shared/data not found");
    return;
  }
  auto loaded = read_spherical_image(path);
  REQUIRE(loaded.ok());
  const SphericalImage& image = loaded->image;
  double best_grid = 1e300, best_wavelet = 1e300;
  // RMSE only (the survey's definition, over the input's pixels); SSIM is in the figures run.
  auto rmse = [&](const std::string& spec) {
    EncodeOptions options;
    options.spec = spec;
    options.context.budget = 8192;
    options.context.precision = Precision::kF16;
    options.fit.threads = 2;
    options.measure = false;
    auto result = encode_image(image, options);
    REQUIRE(result.ok());
    REQUIRE(result->blob.size() <= 8192);
    auto decoded = decode_blob(result->blob);
    REQUIRE(decoded.ok());
    const SphericalImage back = render_like(*decoded->model, image, 2);
    double sum = 0;
    for (size_t i = 0; i < image.data().size(); ++i) sum += std::pow(double(back.data()[i]) - image.data()[i], 2);
    return std::sqrt(sum / image.data().size());
  };
  for (const auto& g : kGrids) best_grid = std::min(best_grid, rmse(g));
  best_wavelet = rmse("haar");
  INFO("best grid RMSE " << best_grid << ", best wavelet RMSE " << best_wavelet);
  CHECK(best_wavelet < best_grid);
}

// The figures of docs/wavelets.md: `sphc_tests "[.wavelet-figures]"`.
TEST_CASE("wavelet figures on every HDR equirect", "[.wavelet-figures]") {
  if (!std::filesystem::exists(kData)) {
    WARN("skipped: ../shared/data not found");
    return;
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(kData)) {
    if (e.path().extension() == ".exr") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  std::printf("| map | budget | model | RMSE | RMSE_sa | SSIM |\n|---|---|---|---|---|---|\n");
  for (const auto& file : files) {
    auto loaded = read_spherical_image(file);
    if (!loaded.ok()) continue;
    for (size_t budget : {4096, 8192, 16384}) {
      std::vector<std::string> specs = kGrids;
      specs.insert(specs.end(), kWavelets.begin(), kWavelets.end());
      for (const auto& spec : specs) {
        const Metrics m = encode_metrics(loaded->image, spec, budget);
        std::printf("| %s | %zu | %s | %.4g | %.4g | %.4f |\n", std::filesystem::path(file).stem().c_str(), budget,
                    spec.c_str(), m.rmse, m.rmse_sa, m.ssim);
        std::fflush(stdout);
      }
    }
  }
}

}  // namespace sphc
