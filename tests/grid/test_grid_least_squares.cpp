// The least-squares grid fit's block sums (grid/least_squares.h) against the exact normal
// equations from taps() at every sample, on every grid model of the sphere, on a cube and an
// equirect input at budgets where the input is tiled.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "grid/grid_test_util.h"
#include "grid/input_tiles.h"
#include "grid/least_squares.h"
#include "target/target.h"

namespace sphc {
namespace {

// A map with a bright lobe, a gradient and ripples: every texel's value matters.
void fill(const Vec3& d, float* out) {
  out[0] = static_cast<float>(0.5 + 0.4 * d.x + 2 * std::exp(20 * (dot(d, normalize(Vec3(1, 2, 3))) - 1)) +
                              0.2 * std::sin(7 * d.y + 3 * d.z));
}

double rmse(const GridModel& model, const Target& target) {
  double sum = 0;
  for (size_t s = 0; s < target.size(); ++s) {
    float out;
    model.eval(target.direction(s), &out);
    const double e = out - target.value(s)[0];
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(target.size()));
}

}  // namespace

TEST_CASE("every grid model: least squares from block sums agrees with taps at every sample", "[grid]") {
  grid_test::for_each_model_on_tiled_inputs(fill, [](GridModel& model, const Target& target) {
    const SphericalImage& image = target.image();
    INFO(model.spec() << " on a " << image.width() << " x " << image.height() << " input");
    REQUIRE(InputTiles(target, model.support_count()).tiled());
    std::vector<float> exact, blocks;
    REQUIRE(least_squares_values(target, model, TapEvaluation::kPerSample, 1, exact).ok());
    REQUIRE(least_squares_values(target, model, TapEvaluation::kBlocks, 1, blocks).ok());
    const auto [lo, hi] = std::minmax_element(exact.begin(), exact.end());
    double largest = 0;
    for (size_t i = 0; i < exact.size(); ++i) largest = std::max<double>(largest, std::abs(blocks[i] - exact[i]));
    model.values() = exact;
    const double rmse_exact = rmse(model, target);
    model.values() = blocks;
    const double rmse_blocks = rmse(model, target);
    UNSCOPED_INFO("largest value difference " << largest / (*hi - *lo) << " of the range; rmse " << rmse_exact
                                              << ", relative change " << (rmse_blocks - rmse_exact) / rmse_exact);
    // Measured at 7150e66: at most 8.3e-4 of the range (hemi lambert/none, texels outside the
    // disc that only horizon samples reach; every other map at most 2.4e-4), RMSE changes at most
    // 3.4e-7. At 818b8d4: at most 2.1e-4 of the range (hemi plain/concentric; octa, tetra, icosa, HEALPix
    // at most 5.3e-5) and RMSE changes of at most 3.0e-7 relative, since the mean interpolation
    // error is taken out of each block (before: 3.7e-4 and 3.2e-6; at aeb0c15, before the
    // blocks shared corners: 3.0e-4 and +2.3e-6; kMaxLocalError 1e-1 instead of 1e-3 gave up
    // to 3.9e-3 of the range).
    CHECK(largest <= 1e-3 * (*hi - *lo));
    CHECK(std::abs(rmse_blocks - rmse_exact) <= 2e-5 * rmse_exact);
  });
}

// The chart grid (ChartGrid, grid/grid_model.h) lets the block sums cut the rows of a block
// that straddles patches where its chart coordinates cross patch borders: each local point's
// patch must be patch_at() of its chart coordinates, and those must not jump between nearby
// directions of one chart (the octahedral fold at the chart's border, where they do, is left
// to the interpolation check and caught by the test above).
TEST_CASE("grid models with a chart grid: each local point's patch follows from its chart coordinates", "[grid]") {
  std::mt19937_64 rng(11);
  size_t models = 0;
  for (const auto& v : grid_test::all_grid_variants()) {
    for (size_t budget : {300u, 4096u}) {
      auto model = grid_test::make_grid(v, budget);
      if (!model || model->chart_grid() == nullptr) continue;
      ++models;
      const ChartGrid& grid = *model->chart_grid();
      INFO(model->spec() << " on the " << to_string(v.domain));
      size_t wrong_patch = 0, same_chart = 0, jumps = 0, local = 0;
      for (int k = 0; k < 20000; ++k) {
        Vec3 d = grid_test::random_direction(rng);
        if (v.domain == Domain::kHemisphere) d.z = std::abs(d.z);
        LocalPoint p, q;
        // Only the hemisphere pair's blend band has no local point (a blended one instead).
        if (!model->local_point(d, &p)) {
          BlendedLocalPoint blended;
          REQUIRE(model->blended_local_point(d, &blended));
          continue;
        }
        ++local;
        const int chart = grid.chart(p.patch);
        const double x = p.patch.i + p.fx, y = p.patch.j + p.fy;
        if (!(grid.patch_at(chart, x, y) == p.patch)) ++wrong_patch;
        // 1e-7 rad moves the chart coordinates by well under 1e-4 texel.
        const Vec3 e = normalize(d + grid_test::random_direction(rng) * 1e-7);
        if (!model->local_point(e, &q) || grid.chart(q.patch) != chart) continue;
        ++same_chart;
        if (std::hypot(q.patch.i + q.fx - x, q.patch.j + q.fy - y) > 1e-4) ++jumps;
      }
      CHECK(wrong_patch == 0);
      CHECK(local > 15000);  // the band: under 1/5 of the sphere at these sizes
      CHECK(same_chart > 0.95 * local);
      CHECK(jumps == 0);
    }
  }
  // octa (sphere, hemisphere), tetra, icosa, HEALPix, Isocube, the six hemi maps (sphere,
  // hemisphere) at two budgets.
  CHECK(models == 36);
}

}  // namespace sphc
