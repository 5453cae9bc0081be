// The blended local form of the sphere's hemisphere pair (GridModel::blended_local_point) and the
// least-squares block sums over it (grid/blended_blocks.h), against taps() at every sample.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "grid/blended_blocks.h"
#include "grid/grid_test_util.h"
#include "grid/input_tiles.h"
#include "target/target.h"

namespace sphc {
namespace {

bool is_hemi(const GridModel& model) { return model.spec().rfind("hemi", 0) == 0; }

// One channel's normal equations, sum w_k w_l and sum w_k v, by support index.
struct Sums {
  std::map<std::pair<uint32_t, uint32_t>, double> products;
  std::map<uint32_t, double> rhs;

  void add(const uint32_t* index, int n, const double* block_products, const double* block_rhs) {
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) products[{index[a], index[b]}] += block_products[a * kMaxTaps + b];
      rhs[index[a]] += block_rhs[a];
    }
  }
  void add_sample(const Tap* t, int n, double v) {
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) products[{t[a].index, t[b].index}] += t[a].weight * t[b].weight;
      rhs[t[a].index] += t[a].weight * v;
    }
  }
};

// The largest difference of any entry of x and y, over the largest entry of y.
template <class Key>
double relative_difference(const std::map<Key, double>& x, const std::map<Key, double>& y) {
  double largest = 0, scale = 0;
  for (const auto& [key, value] : y) scale = std::max(scale, std::abs(value));
  std::map<Key, double> difference = y;
  for (const auto& [key, value] : x) difference[key] -= value;
  for (const auto& [key, value] : difference) largest = std::max(largest, std::abs(value));
  return largest / scale;
}

void fill(const Vec3& d, float* out) {
  out[0] = static_cast<float>(0.5 + 0.4 * d.x + 0.3 * d.z + 0.2 * std::sin(9 * d.y + 4 * d.x));
}

// The band blocks BlendedBlocks takes on `target`: their sums, what taps() at each of their
// samples gives, and how many samples they hold.
struct BandBlocks {
  Sums blocks, exact;
  size_t samples = 0;
};
BandBlocks band_blocks(const GridModel& model, const Target& target, int max_samples_one_by_one) {
  const InputTiles tiles(target, model.support_count());
  BlendedBlocks walk(target, model, tiles, max_samples_one_by_one);
  BandBlocks out;
  tiles.walk(
      0, tiles.unit_count(),
      [&](const InputTiles::Block& b) {
        const InputTiles::Split split = walk.add_block(b);
        if (split != InputTiles::Split::kNone) return split;
        for (int j = b.j0; j < b.j1; ++j) {
          for (int i = b.i0; i < b.i1; ++i) {
            Tap t[kMaxTaps];
            const size_t s = tiles.index(b.face, i, j);
            const int n = model.taps(target.direction(s), t);
            out.exact.add_sample(t, n, target.value(s)[0]);
            ++out.samples;
          }
        }
        return split;
      },
      [](size_t) {});
  walk.finish([&](const uint32_t* index, int n, const double* products, const double* rhs) {
    out.blocks.add(index, n, products, rhs);
  });
  return out;
}

}  // namespace

TEST_CASE("hemi on the sphere: the blended local form gives the taps where there is no local form", "[grid]") {
  std::mt19937_64 rng(7);
  std::vector<Vec3> dirs;
  for (int k = 0; k < 20000; ++k) {
    // Half of them in the band around the equator.
    Vec3 d = grid_test::random_direction(rng);
    if (k % 2 == 0) d = normalize(Vec3(d.x, d.y, d.z * 0.05));
    dirs.push_back(d);
  }
  for (double z : {0.0, 1e-12, -1e-12}) dirs.push_back(normalize(Vec3(0.6, -0.8, z)));
  for (const auto& v : grid_test::all_grid_variants()) {
    for (size_t budget : {300u, 4096u}) {
      auto model = grid_test::make_grid(v, budget);
      if (!model) continue;
      INFO(model->spec() << " on the " << to_string(v.domain));
      size_t blended = 0, both = 0, neither = 0, wrong_taps = 0, bad_blend = 0;
      for (Vec3 d : dirs) {
        if (!in_domain(v.domain, d)) d.z = -d.z;
        LocalPoint local;
        BlendedLocalPoint p;
        const bool has_local = model->local_point(d, &local), has_blend = model->blended_local_point(d, &p);
        both += has_local && has_blend ? 1 : 0;
        neither += !has_local && !has_blend ? 1 : 0;
        if (!has_blend) continue;
        ++blended;
        bad_blend += p.blend > 0 && p.blend < 1 ? 0 : 1;
        Tap exact[kMaxTaps], t[kMaxTaps];
        const int n = model->taps(d, exact);
        bool same = model->blended_taps(p, t) == n;
        for (int k = 0; same && k < n; ++k) same = t[k].index == exact[k].index && t[k].weight == exact[k].weight;
        wrong_taps += same ? 0 : 1;
      }
      CHECK(both == 0);
      CHECK(neither == 0);
      CHECK(wrong_taps == 0);
      CHECK(bad_blend == 0);
      // Only the sphere's hemisphere pair blends, in its band |z| < 1/n.
      if (is_hemi(*model) && v.domain == Domain::kSphere) CHECK(blended * 4 >= dirs.size());
      else CHECK(blended == 0);
    }
  }
}

TEST_CASE("hemi on the sphere: blended band blocks agree with taps at every sample", "[grid]") {
  grid_test::for_each_model_on_tiled_inputs(fill, [](GridModel& model, const Target& target) {
    if (!is_hemi(model)) return;
    const SphericalImage& image = target.image();
    INFO(model.spec() << " on a " << image.width() << " x " << image.height() << " input");
    REQUIRE(InputTiles(target, model.support_count()).tiled());
    const BandBlocks band = band_blocks(model, target, BlendedBlocks::kMaxSamplesOneByOne);
    size_t in_band = 0;
    for (size_t s = 0; s < target.size(); ++s) {
      BlendedLocalPoint p;
      in_band += model.blended_local_point(target.direction(s), &p) ? 1 : 0;
    }
    const double products = relative_difference(band.blocks.products, band.exact.products);
    const double rhs = relative_difference(band.blocks.rhs, band.exact.rhs);
    UNSCOPED_INFO(model.spec() << ": " << band.samples << " of " << in_band << " band samples in blocks; largest difference "
                               << products << " (products), " << rhs << " (right-hand side) of the largest entry");
    // Measured: 71-99 % of the band's samples in blocks, and differences of at most 8.6e-4
    // (products) and 5.1e-4 (right-hand side) of the largest entry; the interpolated local
    // coordinates are off by at most kMaxLocalError (1e-3 texel) at the checked points.
    CHECK(band.samples * 3 >= in_band * 2);
    CHECK(products <= 2e-3);
    CHECK(rhs <= 2e-3);
  });
}

TEST_CASE("hemi on the sphere: blended band blocks in closed form and sample by sample give the same sums", "[grid]") {
  grid_test::for_each_model_on_tiled_inputs(fill, [](GridModel& model, const Target& target) {
    if (!is_hemi(model)) return;
    INFO(model.spec() << " on a " << target.image().width() << " x " << target.image().height() << " input");
    const BandBlocks closed_form = band_blocks(model, target, 0);
    const BandBlocks one_by_one = band_blocks(model, target, std::numeric_limits<int>::max());
    REQUIRE(closed_form.samples == one_by_one.samples);
    REQUIRE(closed_form.samples > 0);
    CHECK(relative_difference(closed_form.blocks.products, one_by_one.blocks.products) <= 1e-10);
    CHECK(relative_difference(closed_form.blocks.rhs, one_by_one.blocks.rhs) <= 1e-10);
  });
}

}  // namespace sphc
