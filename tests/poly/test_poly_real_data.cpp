// The poly families on the real maps of ../shared/data: the blob stays within the budget and
// the error falls as the band count grows. Skips when the data is absent.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "codec/encode.h"
#include "image/io.h"
#include "target/target.h"

namespace sphc {
namespace {

const std::string kData = SPHC_SOURCE_DIR "/../shared/data";

void check_rmse_falls(const std::string& path, const std::string& family, Domain domain, const std::vector<int>& bands) {
  if (!std::filesystem::exists(path)) {
    WARN("skipped: " << path << " not found");
    return;
  }
  auto loaded = read_spherical_image(path);
  INFO(path << ": " << loaded.status().message());
  REQUIRE(loaded.ok());
  double previous = 1e300;
  for (int b : bands) {
    EncodeOptions options;
    options.spec = family + ":bands=" + std::to_string(b);
    options.context.domain = domain;
    options.fit.threads = 2;
    options.measure = false;  // the survey's SSIM is costly on 6 x 1024^2 inputs; rmse below
    auto r = encode_image(loaded->image, options);
    INFO(options.spec << ": " << r.status().message());
    REQUIRE(r.ok());
    // The same configuration chosen by budget: within it.
    EncodeOptions by_budget = options;
    by_budget.spec = family;
    by_budget.context.budget = r->blob.size();
    by_budget.measure = false;
    auto rb = encode_image(loaded->image, by_budget);
    REQUIRE(rb.ok());
    CHECK(rb->blob.size() <= r->blob.size());
    CHECK(rb->spec.find("bands=" + std::to_string(b) + ",") != std::string::npos);
    // The survey's rmse over the domain's pixel centres, channels averaged.
    const Target target(loaded->image, domain);
    const int c = target.channels();
    std::vector<float> out(target.size() * c);
    r->model->eval_batch(target.directions(), out.data());
    double sum = 0;
    for (size_t s = 0; s < target.size(); ++s) {
      for (int ch = 0; ch < c; ++ch) {
        const double e = out[s * c + ch] - target.value(s)[ch];
        sum += e * e;
      }
    }
    const double rmse = std::sqrt(sum / (static_cast<double>(target.size()) * c));
    INFO(options.spec << " rmse " << rmse << " (previous " << previous << ")");
    CHECK(rmse < previous);
    previous = rmse;
  }
}

TEST_CASE("real HDR map: SH rmse falls with bands, on the sphere and the hemisphere", "[poly]") {
  check_rmse_falls(kData + "/hdr/pmndrs-city.exr", "sh", Domain::kSphere, {2, 4, 8});
  check_rmse_falls(kData + "/hdr/pmndrs-forest.exr", "sh", Domain::kHemisphere, {3, 6, 10});
}

TEST_CASE("real maps: hemispherical bases' rmse falls with bands", "[poly]") {
  check_rmse_falls(kData + "/hdr/pmndrs-sky.exr", "hsh", Domain::kHemisphere, {2, 4, 7});
  check_rmse_falls(kData + "/hdr/pmndrs-city.exr", "zernike", Domain::kHemisphere, {2, 5, 9});
  check_rmse_falls(kData + "/hdr/pmndrs-city.exr", "hbasis", Domain::kHemisphere, {2, 4, 6});
  check_rmse_falls(kData + "/hdr/pmndrs-city.exr", "makhotkin", Domain::kHemisphere, {2, 4, 6});
}

TEST_CASE("real NDF and LDR maps: poly fits stay within budget and improve with bands", "[poly]") {
  const std::string ndf = kData + "/ndf";
  const std::string ldr = kData + "/ldr";
  if (!std::filesystem::exists(ndf) || !std::filesystem::exists(ldr)) {
    WARN("skipped: ../shared/data not found");
    return;
  }
  // Small, fixed maps keep the test fast: a 6 x 128^2 NDF and a 6 x 512^2 Quake-named skybox.
  const std::string ndf_map = ndf + "/bunny00", ldr_map = ldr + "/irrlicht";
  check_rmse_falls(ndf_map, "makhotkin", Domain::kHemisphere, {2, 4, 6});
  check_rmse_falls(ndf_map, "zernike", Domain::kHemisphere, {2, 4, 8});
  check_rmse_falls(ldr_map, "sh", Domain::kSphere, {2, 4, 8});
}

}  // namespace
}  // namespace sphc
