// Claims of single grid mappings: equal area (by quadrature), HEALPix ring numbering, Isocube
// inverse, triangle-map storage, and the real-data behaviour under a growing budget.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include "codec/encode.h"
#include "grid/grid_families.h"
#include "grid/grid_test_util.h"
#include "image/io.h"

namespace sphc {

using grid_test::make_grid;
using grid_test::Variant;

namespace {

// Solid angle of each cell (the directions whose largest tap is the support) by quadrature over
// a fine cube map with exact pixel solid angles: per-cell error ~ boundary pixels / cell pixels.
std::vector<double> cell_solid_angles(const GridModel& model, Domain domain, int quadrature_size) {
  const SphericalImage fine = SphericalImage::cube(quadrature_size, 1);
  std::vector<double> area(model.support_count(), 0.0);
  for (size_t p = 0; p < fine.pixel_count(); ++p) {
    const Vec3 d = fine.pixel_direction(p);
    if (!in_domain(domain, d)) continue;
    Tap t[kMaxTaps];
    const int n = model.taps(d, t);
    int best = 0;
    for (int k = 1; k < n; ++k) best = t[k].weight > t[best].weight ? k : best;
    area[t[best].index] += fine.pixel_solid_angle(p);
  }
  return area;
}

}  // namespace

TEST_CASE("equal-area maps have cells of equal solid angle", "[grid]") {
  struct Case {
    std::string spec;
    Domain domain;
    size_t skip_first, skip_last;  // polar-ea: pole supports and the two rows sharing with them
  };
  const std::vector<Case> cases = {
      {"healpix:nside=3", Domain::kSphere, 0, 0},
      {"isocube:size=4", Domain::kSphere, 0, 0},
      {"hemi:proj=lambert,square=concentric,size=6", Domain::kHemisphere, 0, 0},
      {"hemi:proj=lambert,square=concentric,size=5", Domain::kSphere, 0, 0},
      {"polar-ea:size=6", Domain::kSphere, 12, 12 + 2},
      {"polar-ea:size=8", Domain::kHemisphere, 16, 16 + 1},
  };
  for (const auto& c : cases) {
    INFO(c.spec << " on the " << to_string(c.domain));
    auto model = make_grid({c.spec, c.domain}, 0);
    REQUIRE(model);
    const auto area = cell_solid_angles(*model, c.domain, 320);
    const size_t cells = model->support_count() - (c.spec.rfind("polar-ea", 0) == 0 ? (c.domain == Domain::kSphere ? 2 : 1) : 0);
    const double mean = domain_solid_angle(c.domain) / static_cast<double>(cells);
    for (size_t i = c.skip_first; i + c.skip_last < model->support_count(); ++i) {
      if (c.spec.find("hemi") != std::string::npos && c.domain == Domain::kSphere) continue;  // blended band
      REQUIRE(area[i] / mean == Approx(1.0).margin(0.02));
    }
    const auto j = model->describe();
    // describe()'s 128^2-cell estimate converges slowly on cells crossing the maps' kinks.
    CHECK(static_cast<double>(j["area_deviation"][0]) == Approx(1.0).margin(0.01));
    CHECK(static_cast<double>(j["area_deviation"][1]) == Approx(1.0).margin(0.01));
  }
  // The same quadrature tells a non-equal-area map apart: the cube's cells differ by 5x.
  auto cube = make_grid({"cube:size=4", Domain::kSphere}, 0);
  const auto area = cell_solid_angles(*cube, Domain::kSphere, 320);
  CHECK(*std::max_element(area.begin(), area.end()) / *std::min_element(area.begin(), area.end()) > 2.0);
}

TEST_CASE("area deviations in the limit match the survey where it is right", "[grid]") {
  auto deviation = [](const std::string& spec, Domain domain) {
    auto model = make_grid({spec, domain}, 0);
    const auto j = model->describe();
    return std::pair<double, double>(j["area_deviation"][0], j["area_deviation"][1]);
  };
  auto [plo, phi] = deviation("polar:size=8", Domain::kSphere);
  CHECK(plo < 0.03);  // the pole row at 128 rows; -> 0
  CHECK(phi == Approx(kPi / 2).epsilon(1e-4));
  auto [olo, ohi] = deviation("octa:size=8", Domain::kSphere);
  CHECK(olo < ohi);
  auto [hlo, hhi] = deviation("hemi:proj=plain,square=concentric,size=8", Domain::kHemisphere);
  CHECK(hlo == Approx(0.5).margin(0.01));  // survey: [1/2, inf]
  CHECK(hhi > 5);                          // diverges at the horizon
  auto [elo, ehi] = deviation("hemi:proj=lambert,square=elliptic,size=8", Domain::kHemisphere);
  CHECK(elo < 0.05);  // survey: [0, 4/pi]; the corner cell at 128^2
  CHECK(ehi == Approx(4 / kPi).epsilon(1e-4));
}

TEST_CASE("HEALPix: ring numbering follows the standard", "[grid]") {
  for (int nside : {1, 2, 3, 4, 5}) {
    INFO("nside " << nside);
    const size_t npix = 12ull * nside * nside;
    std::vector<int> seen(npix, 0);
    auto model = make_grid({"healpix:nside=" + std::to_string(nside), Domain::kSphere}, 0);
    for (int face = 0; face < 12; ++face) {
      for (int iy = 0; iy < nside; ++iy) {
        for (int ix = 0; ix < nside; ++ix) {
          const uint32_t ring = healpix_xyf_to_ring(nside, ix, iy, face);
          REQUIRE(ring < npix);
          ++seen[ring];
          // pix2loc(RING) of the index is the centre of face pixel (ix, iy) found by xyf2loc
          // (the model's taps at that centre give the same ring pixel full weight).
          const Vec3 c = healpix_ring_centre(nside, ring);
          Tap t[kMaxTaps];
          const int n = model->taps(c, t);
          int best = 0;
          for (int k = 1; k < n; ++k) best = t[k].weight > t[best].weight ? k : best;
          REQUIRE(t[best].index == ring);
          REQUIRE(t[best].weight == Approx(1.0).margin(1e-9));
        }
      }
    }
    for (int s : seen) REQUIRE(s == 1);
    // RING order: z does not increase; within a ring (same z) phi increases from near 0.
    for (size_t p = 1; p < npix; ++p) {
      const Vec3 a = healpix_ring_centre(nside, p - 1), b = healpix_ring_centre(nside, p);
      REQUIRE(b.z <= a.z + 1e-12);
      if (std::abs(a.z - b.z) < 1e-12) REQUIRE(to_spherical(b).phi > to_spherical(a).phi);
    }
  }
  // The standard's first pixels: nside 1, pixel 0 at phi = pi/4 north, pixel 4 at phi = 0, z = 0.
  const Vec3 p0 = healpix_ring_centre(1, 0), p4 = healpix_ring_centre(1, 4);
  CHECK(p0.z == Approx(2.0 / 3.0));
  CHECK(to_spherical(p0).phi == Approx(kPi / 4));
  CHECK(p4.z == Approx(0).margin(1e-12));
  CHECK(p4.x == Approx(1));
}

TEST_CASE("Isocube: the remapping is invertible and lands on the cube", "[grid]") {
  std::mt19937_64 rng(7);
  std::vector<Vec3> dirs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, normalize(Vec3(1, 1, 0))};
  for (double z : {2.0 / 3.0, -2.0 / 3.0, 0.666, 0.667}) dirs.emplace_back(std::sqrt(1 - z * z), 0.0, z);
  for (int k = 0; k < 5000; ++k) dirs.push_back(grid_test::random_direction(rng));
  for (const Vec3& d : dirs) {
    const Vec3 c = isocube_to_cube(d);
    REQUIRE(std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)}) == Approx(1.0).epsilon(1e-12));
    REQUIRE(angle_between(isocube_from_cube(c), d) < 1e-9);
  }
}

TEST_CASE("triangle maps: storage is F (n^2 - 1) / 2 + V, every address used once", "[grid]") {
  for (const auto& [name, faces, vertices] : {std::tuple{"tetra", 4, 4}, std::tuple{"icosa", 20, 12}}) {
    for (int n : {1, 2, 3, 7}) {
      auto model = make_grid({std::string(name) + ":size=" + std::to_string(n), Domain::kSphere}, 0);
      REQUIRE(model);
      REQUIRE(model->support_count() == static_cast<size_t>(faces * (n * n - 1) / 2 + vertices));
      // Each support is reached at its own direction with weight 1 (grid vertices are exact).
      for (size_t i = 0; i < model->support_count(); ++i) {
        Tap t[kMaxTaps];
        const int k = model->taps(model->support_direction(i), t);
        double w = 0;
        for (int j = 0; j < k; ++j) w += t[j].index == i ? t[j].weight : 0;
        REQUIRE(w == Approx(1.0).margin(1e-9));
      }
    }
  }
}

TEST_CASE("grid models on real LDR, HDR and NDF maps: within budget, error falls with budget", "[grid]") {
  const std::string data = SPHC_SOURCE_DIR "/../shared/data";
  const std::vector<std::string> inputs = {data + "/ldr/redeclipse-skyboxes-clouds", data + "/hdr/pmndrs-city.exr",
                                           data + "/ndf"};
  if (!std::filesystem::exists(data)) {
    WARN("skipped: ../shared/data not found");
    return;
  }
  for (std::string path : inputs) {
    if (path.ends_with("/ndf")) {
      std::vector<std::string> entries;
      for (const auto& e : std::filesystem::directory_iterator(path)) entries.push_back(e.path().string());
      std::sort(entries.begin(), entries.end());
      if (entries.empty()) continue;
      path = entries.front();
    }
    auto loaded = read_spherical_image(path);
    REQUIRE(loaded.ok());
    // Small copies keep the test fast: every fit sees a 32^2-per-face cube resampling.
    const SphericalImage& full = loaded->image;
    SphericalImage image = SphericalImage::cube(32, full.channels());
    image.fill([&](const Vec3& d, float* out) { full.lookup(d, out); });
    for (const char* spec : {"polar", "polar-ea", "cube", "hemi", "octa", "tetra", "icosa", "healpix", "isocube"}) {
      double previous = 1e300;
      for (size_t budget : {1024u, 4096u, 16384u}) {
        EncodeOptions options;
        options.spec = spec;
        options.context.budget = budget;
        auto result = encode_image(image, options);
        INFO(path << " " << spec << " " << budget);
        REQUIRE(result.ok());
        CHECK(result->blob.size() <= budget);
        CHECK(result->metrics.rmse < previous * 1.0001);
        previous = result->metrics.rmse;
      }
    }
  }
}

}  // namespace sphc
