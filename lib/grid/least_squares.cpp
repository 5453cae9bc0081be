#include "grid/least_squares.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <optional>
#include <utility>

#include "core/parallel.h"
#include "grid/blended_blocks.h"
#include "grid/block_poly.h"
#include "grid/input_tiles.h"
#include "grid/tile_lattice.h"

namespace sphc {
namespace {

// A^T A as sparse rows of (column, value), and A^T b. An interpolation couples only
// neighbours, so the rows are short lists.
class NormalEquations {
 public:
  NormalEquations() = default;  // empty: the neutral element of merge()
  NormalEquations(size_t supports, int channels)
      : channels_(channels), rows_(supports), rhs_(supports * channels, 0.0), run_rhs_(kMaxTaps * channels) {}

  bool empty() const { return rows_.empty(); }
  const std::vector<std::vector<std::pair<uint32_t, double>>>& rows() const { return rows_; }
  const std::vector<double>& rhs() const { return rhs_; }

  // One sample's taps and values. Consecutive samples mostly have the same taps (an input row
  // crosses a cell in many samples): their products go into a dense block, added to the rows
  // when the taps change, so the row search runs once per run of samples instead of n^2 times
  // per sample.
  void add_sample(const Tap* t, int n, const float* v) {
    bool same = n == run_n_;
    for (int a = 0; same && a < n; ++a) same = t[a].index == run_index_[a];
    if (!same) {
      flush_run();
      run_n_ = n;
      for (int a = 0; a < n; ++a) run_index_[a] = t[a].index;
      std::fill(run_products_, run_products_ + kMaxTaps * kMaxTaps, 0.0);
      std::fill(run_rhs_.begin(), run_rhs_.end(), 0.0);
    }
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) run_products_[a * kMaxTaps + b] += t[a].weight * t[b].weight;
      for (int ch = 0; ch < channels_; ++ch) run_rhs_[a * channels_ + ch] += t[a].weight * v[ch];
    }
  }

  // A dense block over n supports: products[a * kMaxTaps + b], rhs[a * channels + ch].
  void add_block(const uint32_t* index, int n, const double* products, const double* rhs) {
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) add_entry(index[a], index[b], products[a * kMaxTaps + b]);
      for (int ch = 0; ch < channels_; ++ch) rhs_[index[a] * channels_ + ch] += rhs[a * channels_ + ch];
    }
  }

  // Adds what is pending; call before merge() and before reading the rows.
  void finish() { flush_run(); }

  void merge(const NormalEquations& other) {
    for (size_t i = 0; i < other.rows_.size(); ++i) {
      for (const auto& [j, value] : other.rows_[i]) add_entry(static_cast<uint32_t>(i), j, value);
    }
    for (size_t i = 0; i < rhs_.size(); ++i) rhs_[i] += other.rhs_[i];
  }

 private:
  void add_entry(uint32_t i, uint32_t j, double value) {
    auto& row = rows_[i];
    auto it = std::find_if(row.begin(), row.end(), [&](const auto& e) { return e.first == j; });
    if (it == row.end()) row.emplace_back(j, value);
    else it->second += value;
  }
  void flush_run() {
    if (run_n_ > 0) add_block(run_index_, run_n_, run_products_, run_rhs_.data());
    run_n_ = 0;
  }

  int channels_ = 0;
  std::vector<std::vector<std::pair<uint32_t, double>>> rows_;
  std::vector<double> rhs_;
  uint32_t run_index_[kMaxTaps] = {};
  int run_n_ = 0;
  double run_products_[kMaxTaps * kMaxTaps] = {};
  std::vector<double> run_rhs_;
};

// The column offsets t = 0 .. kTile - 1 of a block row, their squares, and the prefix sums
// sum[p][k] = sum_{t < k} t^p (p <= 4), for the runs of a row (BlockAccumulator::add_rows).
struct ColumnPowers {
  double power[3][InputTiles::kTile] = {};
  double sum[5][InputTiles::kTile + 1] = {};
};
constexpr ColumnPowers column_powers() {
  ColumnPowers c;
  for (int t = 0; t < InputTiles::kTile; ++t) {
    double power = 1;
    for (int p = 0; p < 5; ++p, power *= t) {
      if (p < 3) c.power[p][t] = power;
      c.sum[p][t + 1] = c.sum[p][t] + power;
    }
  }
  return c;
}
constexpr ColumnPowers kColumns = column_powers();

// Sums over the samples of one patch from which its normal-equation block follows:
// geometry[p][q] = sum fx^p fy^q (p, q <= 2), value[(2 p + q) * channels + ch] = sum fx^p fy^q v
// (p, q <= 1).
struct PatchSums {
  LocalPoint::Patch patch;
  double geometry[3][3] = {};
  std::vector<double> value;
};

struct PatchHash {
  size_t operator()(const LocalPoint::Patch& p) const {
    return (static_cast<size_t>(p.chart) * 0x9E3779B97F4A7C15ull) ^ (static_cast<size_t>(p.i) * 0xC2B2AE3D27D4EB4Full) ^
           static_cast<size_t>(p.j);
  }
};

// The local points of a tile lattice (grid/tile_lattice.h), with the pixels' directions.
class LocalPointLattice {
 public:
  LocalPointLattice(const GridModel& model, const InputTiles& tiles) : model_(model), tiles_(tiles) {}

  void enter(const InputTiles::Block& b) { lattice_.enter(b); }

  // The local point at pixel (i, j) of the current tile's face, i - ti in [0, kTile], likewise j;
  // false where the model has none, and then *d is the pixel's direction (for taps()).
  bool at(int i, int j, LocalPoint* p, Vec3* d = nullptr) {
    const Entry& e = lattice_.at(i, j, [&](int face, int pi, int pj) {
      Entry computed;
      computed.direction = tiles_.direction(face, pi, pj);
      computed.local = model_.local_point(computed.direction, &computed.point);
      return computed;
    });
    *p = e.point;
    if (d) *d = e.direction;
    return e.local;
  }

 private:
  struct Entry {
    LocalPoint point;
    Vec3 direction;
    bool local = false;
  };
  const GridModel& model_;
  const InputTiles& tiles_;
  TileLattice<Entry> lattice_;
};

// The walk's state for one chunk of the input: the normal equations of the samples taken one by
// one, and the sums of the patches the blocks fell into.
class BlockAccumulator {
 public:
  BlockAccumulator(const Target& target, const GridModel& model, const InputTiles& tiles)
      : target_(target), model_(model), tiles_(tiles), channels_(model.channels()),
        equations_(model.support_count(), model.channels()), row_moments_(3 * static_cast<size_t>(channels_)),
        block_moments_(9 * static_cast<size_t>(channels_)), lattice_(model, tiles), blended_(target, model, tiles) {}

  void add_sample(size_t s) {
    Tap t[kMaxTaps];
    const int n = model_.taps(target_.direction(s), t);
    equations_.add_sample(t, n, target_.value(s));
  }

  // The closed-form sums of block b when its local coordinates pass the checks; else a block
  // of at most 2 x 2 is added sample by sample from the samples' local points, and a larger one
  // is refused: split across its columns when only its right corners are in another patch
  // than its left ones, across its rows likewise, else in four. The local coordinates are
  // interpolated between the block's first pixel and the first pixel past it (the face's last
  // pixel at its edge), so that neighbouring blocks share corners (TileLattice). A block whose
  // corners lie in several patches of one chart of a model with a chart grid is summed row by
  // row in that chart's coordinates (add_rows).
  InputTiles::Split add_block(const InputTiles::Block& b) {
    using Split = InputTiles::Split;
    lattice_.enter(b);
    // A block one sample wide has one column of local coordinates (and no corner past it).
    const int e_i = b.i1 - b.i0 > 1 ? std::min(b.i1, tiles_.width() - 1) : b.i0;
    const int e_j = b.j1 - b.j0 > 1 ? std::min(b.j1, tiles_.height() - 1) : b.j0;
    const double da = e_i - b.i0, db = e_j - b.j0;
    const int ci[4] = {b.i0, e_i, b.i0, e_i}, cj[4] = {b.j0, b.j0, e_j, e_j};
    LocalPoint corner[4];
    bool local = true;
    for (int k = 0; k < 4; ++k) local = lattice_.at(ci[k], cj[k], &corner[k]) && local;
    if (!local) {
      // The model's blend (grid/blended_blocks.h) sums the block in closed form or says how to
      // split it; a refused block of at most 2 x 2 is added sample by sample below.
      const Split split = blended_.add_block(b);
      if (split == Split::kNone || !b.small()) return split;
    }
    const auto same = [&](int k, int l) { return corner[k].patch == corner[l].patch; };
    const bool one_patch = local && same(0, 1) && same(0, 2) && same(0, 3);
    if (!one_patch && local && model_.chart_grid() != nullptr) {
      if (const auto split = add_in_chart(b, corner, da, db, *model_.chart_grid())) return *split;
    }
    if (!one_patch) {
      if (b.small()) {
        add_samples(b);
        return Split::kNone;
      }
      const bool across_i = same(0, 2) && same(1, 3), across_j = same(0, 1) && same(2, 3);
      return across_i ? Split::kColumns : across_j ? Split::kRows : Split::kBoth;
    }
    const BlockPoly<2> fx = bilinear(corner[0].fx, corner[1].fx, corner[2].fx, corner[3].fx);
    const BlockPoly<2> fy = bilinear(corner[0].fy, corner[1].fy, corner[2].fy, corner[3].fy);
    double mean[2] = {0, 0};
    if (!b.small()) {
      const Split split = check_interpolation(b, fx, fy, da, db, mean, [&](const LocalPoint& p, double* cx, double* cy) {
        *cx = p.fx;
        *cy = p.fy;
        return p.patch == corner[0].patch;
      });
      if (split != Split::kNone) return split;
    }
    add_moments(b, offset(fx, -mean[0]), offset(fy, -mean[1]), da, db, sums_of(corner[0].patch));
    return Split::kNone;
  }

  // Block b, whose corners lie in several patches, in the chart coordinates of `grid` (add_rows)
  // when its corners lie in one chart and the interpolation holds: kNone when added, the split
  // that should make the interpolation hold for a block larger than 2 x 2, else nothing (the
  // block is for add_block's other ways).
  std::optional<InputTiles::Split> add_in_chart(const InputTiles::Block& b, const LocalPoint* corner, double da,
                                                double db, const ChartGrid& grid) {
    using Split = InputTiles::Split;
    const int chart = grid.chart(corner[0].patch);
    for (int k = 1; k < 4; ++k) {
      if (grid.chart(corner[k].patch) != chart) return std::nullopt;
    }
    const auto x = [](const LocalPoint& p) { return p.patch.i + p.fx; };
    const auto y = [](const LocalPoint& p) { return p.patch.j + p.fy; };
    const BlockPoly<2> px = bilinear(x(corner[0]), x(corner[1]), x(corner[2]), x(corner[3]));
    const BlockPoly<2> py = bilinear(y(corner[0]), y(corner[1]), y(corner[2]), y(corner[3]));
    double mean[2];
    // Checked also when small: a chart's coordinates can jump (the octahedral fold), and unlike
    // one patch's corners, a chart's do not rule that out.
    const Split split = check_interpolation(b, px, py, da, db, mean, [&](const LocalPoint& p, double* cx, double* cy) {
      *cx = x(p);
      *cy = y(p);
      return grid.chart(p.patch) == chart;
    });
    if (split != Split::kNone) return b.small() ? std::nullopt : std::optional(split);
    if (!add_rows(b, offset(px, -mean[0]), offset(py, -mean[1]), da, db, grid, chart)) return std::nullopt;
    return Split::kNone;
  }

  // The samples of a block, each from its own local point (taps() where it has none).
  void add_samples(const InputTiles::Block& b) {
    for (int j = b.j0; j < b.j1; ++j) {
      for (int i = b.i0; i < b.i1; ++i) {
        LocalPoint p;
        Vec3 d;
        Tap t[kMaxTaps];
        const int n = lattice_.at(i, j, &p, &d) ? model_.local_taps(p, t) : model_.taps(d, t);
        equations_.add_sample(t, n, target_.value(tiles_.index(b.face, i, j)));
      }
    }
  }

  NormalEquations finish() {
    for (const PatchSums& sums : patches_) add_patch(sums);
    blended_.finish([&](const uint32_t* index, int n, const double* products, const double* rhs) {
      equations_.add_block(index, n, products, rhs);
    });
    equations_.finish();
    return std::move(equations_);
  }

 private:
  // Whether the coordinates px, py interpolated from block b's corners hold across it: kNone
  // when coords(p, &x, &y) at its centre and at the midpoint of its first row are within
  // kMaxLocalError of them, and then mean[0], mean[1] are the means of their errors over the
  // block; else the split that should bring the error within it (coords() false: the point is
  // not in the corners' patch or chart, split in four).
  // Bilinear interpolation's error is e = alpha a (1 - a) + beta b (1 - b) to second order (the
  // a b term is reproduced): the midpoint of the first row gives A = alpha / 4, the centre
  // A + B with B = beta / 4, and the largest error in the block is max(|A|, |B|, |A + B|).
  // Halving the columns quarters A, halving the rows quarters B: a split in two where that
  // suffices for both coordinates, else in four. Taking out the mean error (about
  // (2/3)(A + B)) leaves the interpolated coordinates unbiased, and their largest error no
  // larger, to that order.
  template <class Coords>
  InputTiles::Split check_interpolation(const InputTiles::Block& b, const BlockPoly<2>& px, const BlockPoly<2>& py,
                                        double da, double db, double* mean, Coords&& coords) {
    using Split = InputTiles::Split;
    const int mi[2] = {b.centre_i(), b.centre_i()}, mj[2] = {b.centre_j(), b.j0};
    double ex[2], ey[2];
    for (int k = 0; k < 2; ++k) {
      LocalPoint p;
      double x, y;
      if (!lattice_.at(mi[k], mj[k], &p) || !coords(p, &x, &y)) return Split::kBoth;
      const double a = da > 0 ? (mi[k] - b.i0) / da : 0, bb = db > 0 ? (mj[k] - b.j0) / db : 0;
      ex[k] = px.at(a, bb) - x;
      ey[k] = py.at(a, bb) - y;
    }
    const auto largest = [](double a_x, double b_x, double a_y, double b_y) {
      return std::max({std::abs(a_x), std::abs(b_x), std::abs(a_x + b_x), std::abs(a_y), std::abs(b_y),
                       std::abs(a_y + b_y)});
    };
    const double ax = ex[1], bx = ex[0] - ex[1], ay = ey[1], by = ey[0] - ey[1];
    if (largest(ax, bx, ay, by) > kMaxLocalError) {
      const double columns = largest(ax / 4, bx, ay / 4, by), rows = largest(ax, bx / 4, ay, by / 4);
      if (std::min(columns, rows) > kMaxLocalError) return Split::kBoth;
      return columns <= rows ? Split::kColumns : Split::kRows;
    }
    // The mean of t (1 - t) over the samples t = k / d (k < n), over its value at the probe t_m.
    const auto mean_over_probe = [](int n, double d, double t_m) {
      const double at_probe = t_m * (1 - t_m);
      return at_probe > 0 ? (kColumns.sum[1][n] / d - kColumns.sum[2][n] / (d * d)) / n / at_probe : 0.0;
    };
    const double ma = mean_over_probe(b.i1 - b.i0, da, da > 0 ? (mi[0] - b.i0) / da : 0);
    const double mb = mean_over_probe(b.j1 - b.j0, db, db > 0 ? (mj[0] - b.j0) / db : 0);
    mean[0] = ax * ma + bx * mb;
    mean[1] = ay * ma + by * mb;
    return Split::kNone;
  }

  // The samples of block b, whose corners lie in several patches of chart `chart` of `grid`,
  // row by row: along a row the chart coordinates (X, Y), taken as px, py, are linear in the
  // column, so the row is cut into runs of one patch where X, Y (and X + Y for triangles) cross
  // integers, and each run's sums follow from power sums of its columns. False (nothing added)
  // where the block spans more than kTile patches in one direction.
  bool add_rows(const InputTiles::Block& b, const BlockPoly<2>& px, const BlockPoly<2>& py, double da, double db,
                const ChartGrid& grid, int chart) {
    const bool triangles = grid.shape() == ChartGrid::Shape::kTriangles;
    const auto span = [](double v00, double v10, double v01, double v11) {
      return std::floor(std::max({v00, v10, v01, v11})) - std::floor(std::min({v00, v10, v01, v11}));
    };
    const double x[4] = {px.at(0, 0), px.at(1, 0), px.at(0, 1), px.at(1, 1)};
    const double y[4] = {py.at(0, 0), py.at(1, 0), py.at(0, 1), py.at(1, 1)};
    if (span(x[0], x[1], x[2], x[3]) > InputTiles::kTile || span(y[0], y[1], y[2], y[3]) > InputTiles::kTile ||
        (triangles && span(x[0] + y[0], x[1] + y[1], x[2] + y[2], x[3] + y[3]) > InputTiles::kTile)) {
      return false;
    }
    const int n = b.i1 - b.i0;
    for (int j = b.j0; j < b.j1; ++j) {
      // X = x0 + x1 t at column b.i0 + t, likewise Y.
      const double bj = db > 0 ? (j - b.j0) / db : 0;
      const double x0 = px.c[0][0] + px.c[0][1] * bj, x1 = da > 0 ? (px.c[1][0] + px.c[1][1] * bj) / da : 0;
      const double y0 = py.c[0][0] + py.c[0][1] * bj, y1 = da > 0 ? (py.c[1][0] + py.c[1][1] * bj) / da : 0;
      int cuts[3 * (InputTiles::kTile + 1) + 1];
      int count = 0;
      add_cuts(x0, x1, n, cuts, &count);
      add_cuts(y0, y1, n, cuts, &count);
      if (triangles) add_cuts(x0 + y0, x1 + y1, n, cuts, &count);
      std::sort(cuts, cuts + count);
      cuts[count++] = n;
      const float* v = target_.value(tiles_.index(b.face, b.i0, j));
      // Runs [begin, end) between cuts; neighbouring runs of one patch (a cut where the patch
      // is clamped at the chart's edge) are summed as one.
      int begin = 0;
      LocalPoint::Patch patch{};
      for (int k = 0, start = 0; k < count; ++k) {
        const int end = cuts[k];
        if (end <= start) continue;
        const double t = 0.5 * (start + end - 1);
        const LocalPoint::Patch run = grid.patch_at(chart, x0 + x1 * t, y0 + y1 * t);
        if (start > 0 && !(run == patch)) {
          add_run(v, begin, start, x0 - patch.i, x1, y0 - patch.j, y1, sums_of(patch));
          begin = start;
        }
        patch = run;
        start = end;
      }
      add_run(v, begin, n, x0 - patch.i, x1, y0 - patch.j, y1, sums_of(patch));
    }
    return true;
  }

  // The columns t in (0, n) at which g0 + g1 t crosses an integer, the first sample past each.
  static void add_cuts(double g0, double g1, int n, int* cuts, int* count) {
    if (g1 == 0 || n < 2) return;
    const double last = g0 + g1 * (n - 1);
    for (double m = std::floor(std::min(g0, last)) + 1; m <= std::max(g0, last); ++m) {
      const int t = static_cast<int>(std::ceil((m - g0) / g1));
      if (t > 0 && t < n) cuts[(*count)++] = t;
    }
  }

  // Adds the samples t in [begin, end) of a row, values v[t * channels], at local coordinates
  // fx = u0 + u1 t, fy = w0 + w1 t, to the patch's sums.
  void add_run(const float* v, int begin, int end, double u0, double u1, double w0, double w1, PatchSums& sums) {
    const int c = channels_;
    double* r = row_moments_.data();
    row_moments(v + static_cast<size_t>(begin) * c, end - begin, kColumns.power[1] + begin, kColumns.power[2] + begin, r);
    double power_sum[5];
    for (int p = 0; p < 5; ++p) power_sum[p] = kColumns.sum[p][end] - kColumns.sum[p][begin];
    // fx^p and fy^q as polynomials in t (coefficients of 1, t, t^2).
    const double f[3][3] = {{1, 0, 0}, {u0, u1, 0}, {u0 * u0, 2 * u0 * u1, u1 * u1}};
    const double g[3][3] = {{1, 0, 0}, {w0, w1, 0}, {w0 * w0, 2 * w0 * w1, w1 * w1}};
    for (int p = 0; p < 3; ++p) {
      for (int q = 0; q < 3; ++q) {
        double sum = 0;
        for (int k = 0; k <= p; ++k) {
          for (int l = 0; l <= q; ++l) sum += f[p][k] * g[q][l] * power_sum[k + l];
        }
        sums.geometry[p][q] += sum;
      }
    }
    for (int p = 0; p < 2; ++p) {
      for (int q = 0; q < 2; ++q) {
        for (int ch = 0; ch < c; ++ch) {
          double sum = 0;
          for (int k = 0; k <= p; ++k) {
            for (int l = 0; l <= q; ++l) sum += f[p][k] * g[q][l] * r[(k + l) * c + ch];
          }
          sums.value[(2 * p + q) * c + ch] += sum;
        }
      }
    }
  }

  // A patch's sums, kept until the chunk ends: a patch's taps at its corners are computed once
  // (they can cost a face search each), however often the walk comes back to it. The few
  // patches met last are looked up first: the rows of a block that straddles patches alternate
  // between them.
  PatchSums& sums_of(const LocalPoint::Patch& patch) {
    for (size_t k : recent_) {
      if (k < patches_.size() && patches_[k].patch == patch) return patches_[k];
    }
    const auto [it, added] = patch_index_.try_emplace(patch, patches_.size());
    if (added) patches_.push_back({patch, {}, std::vector<double>(4 * static_cast<size_t>(channels_), 0.0)});
    recent_[next_recent_++ % std::size(recent_)] = it->second;
    return patches_[it->second];
  }

  // Adds block b's sums to its patch's, fx and fy as polynomials in (a, b).
  void add_moments(const InputTiles::Block& b, const BlockPoly<2>& fx, const BlockPoly<2>& fy, double da, double db,
                   PatchSums& sums) {
    const int c = channels_;
    // Power sums of the pixel coordinates, and the value moments V[(3 p + q) c + ch] =
    // sum a^p b^q v: per row the moments in a, then weighted by the row's b^q.
    double sa[5] = {}, sb[5] = {};
    double a_of[InputTiles::kTile], a2_of[InputTiles::kTile];
    for (int i = b.i0; i < b.i1; ++i) {
      const double a = da > 0 ? (i - b.i0) / da : 0;
      a_of[i - b.i0] = a;
      a2_of[i - b.i0] = a * a;
      double power = 1;
      for (int p = 0; p < 5; ++p, power *= a) sa[p] += power;
    }
    std::fill(block_moments_.begin(), block_moments_.end(), 0.0);
    for (int j = b.j0; j < b.j1; ++j) {
      const double bj = db > 0 ? (j - b.j0) / db : 0;
      double power = 1;
      for (int q = 0; q < 5; ++q, power *= bj) sb[q] += power;
      const float* v = target_.value(tiles_.index(b.face, b.i0, j));
      const int n = b.i1 - b.i0;
      const double bq[3] = {1, bj, bj * bj};
      double* m = block_moments_.data();
      switch (c) {
        case 1: add_row_moments<1>(v, n, a_of, a2_of, bq, 1, row_moments_.data(), m); break;
        case 3: add_row_moments<3>(v, n, a_of, a2_of, bq, 3, row_moments_.data(), m); break;
        case 4: add_row_moments<4>(v, n, a_of, a2_of, bq, 4, row_moments_.data(), m); break;
        default: add_row_moments<0>(v, n, a_of, a2_of, bq, c, row_moments_.data(), m); break;
      }
    }
    const BlockPoly<3> fx2 = fx * fx, fy2 = fy * fy, fxy = fx * fy;
    const BlockPoly<4> fx2y = fx2 * fy, fxy2 = fx * fy2;
    const BlockPoly<5> fx2y2 = fx2 * fy2;
    double(&g)[3][3] = sums.geometry;
    g[0][0] += static_cast<double>(b.i1 - b.i0) * (b.j1 - b.j0);
    g[1][0] += fx.block_sum(sa, sb);
    g[0][1] += fy.block_sum(sa, sb);
    g[1][1] += fxy.block_sum(sa, sb);
    g[2][0] += fx2.block_sum(sa, sb);
    g[0][2] += fy2.block_sum(sa, sb);
    g[2][1] += fx2y.block_sum(sa, sb);
    g[1][2] += fxy2.block_sum(sa, sb);
    g[2][2] += fx2y2.block_sum(sa, sb);
    for (int ch = 0; ch < c; ++ch) {
      sums.value[0 * c + ch] += block_moments_[ch];
      sums.value[1 * c + ch] += value_sum(fy, ch);   // p = 0, q = 1
      sums.value[2 * c + ch] += value_sum(fx, ch);   // p = 1, q = 0
      sums.value[3 * c + ch] += value_sum(fxy, ch);  // p = q = 1
    }
  }

  // r[p c + ch] = sum_k a_k^p v_k (p <= 2) over a row of n samples, values v[k * c], a[k] and
  // a2[k] = a[k]^2 the samples' a.
  void row_moments(const float* v, int n, const double* a, const double* a2, double* r) const {
    switch (channels_) {
      case 1: row_moments<1>(v, n, a, a2, 1, r); break;
      case 3: row_moments<3>(v, n, a, a2, 3, r); break;
      case 4: row_moments<4>(v, n, a, a2, 4, r); break;
      default: row_moments<0>(v, n, a, a2, channels_, r); break;
    }
  }
  // Adds one row of n samples, at row coordinate powers bq (1, b, b^2), to the value moments
  // m[(3 p + q) c + ch] = sum a^p b^q v, r holding the row's moments (row_moments). Out of line:
  // inlined, the code of its loop (once per sample) varied with the code around it, by up to a
  // sixth of the cube's whole fit between builds of the same algorithm.
  template <int C>
  [[gnu::noinline]] static void add_row_moments(const float* v, int n, const double* a, const double* a2, const double* bq, int c,
                              double* r, double* m) {
    row_moments<C>(v, n, a, a2, c, r);
    const int cc = C > 0 ? C : c;
    for (int p = 0; p < 3; ++p) {
      for (int q = 0; q < 3; ++q) {
        for (int ch = 0; ch < cc; ++ch) m[(3 * p + q) * cc + ch] += bq[q] * r[p * cc + ch];
      }
    }
  }
  // C = c lets the sums live in registers (the inner loop runs once per sample); C = 0: any c.
  template <int C>
  static void row_moments(const float* v, int n, const double* a, const double* a2, int c, double* r) {
    if constexpr (C == 0) {
      std::fill(r, r + 3 * c, 0.0);
      for (int k = 0; k < n; ++k, v += c) {
        for (int ch = 0; ch < c; ++ch) {
          r[ch] += v[ch];
          r[c + ch] += a[k] * v[ch];
          r[2 * c + ch] += a2[k] * v[ch];
        }
      }
    } else {
      double r0[C] = {}, r1[C] = {}, r2[C] = {};
      for (int k = 0; k < n; ++k, v += C) {
        for (int ch = 0; ch < C; ++ch) {
          const double x = v[ch];
          r0[ch] += x;
          r1[ch] += a[k] * x;
          r2[ch] += a2[k] * x;
        }
      }
      for (int ch = 0; ch < C; ++ch) {
        r[ch] = r0[ch];
        r[C + ch] = r1[ch];
        r[2 * C + ch] = r2[ch];
      }
    }
  }

  // sum fx^p fy^q v over the block for the polynomial fx^p fy^q (degree <= 2 in a and in b):
  // its coefficients times the value moments.
  template <int N>
  double value_sum(const BlockPoly<N>& poly, int ch) const {
    static_assert(N <= 3);
    double sum = 0;
    for (int p = 0; p < N; ++p) {
      for (int q = 0; q < N; ++q) sum += poly.c[p][q] * block_moments_[(3 * p + q) * channels_ + ch];
    }
    return sum;
  }

  // A patch's normal-equation block: the weights are bilinear in (fx, fy), so with
  // phi = ((1 - fx)(1 - fy), fx (1 - fy), (1 - fx) fy, fx fy) and W[c] the taps at the patch's
  // unit corner c, w_k = sum_c phi_c W[c]_k, and sum w_k w_l = W^T (sum phi phi^T) W.
  void add_patch(const PatchSums& sums) {
    const int c = channels_;
    Tap corner[4][kMaxTaps];
    int n = 0;
    for (int k = 0; k < 4; ++k) {
      const int count = model_.local_taps({sums.patch, static_cast<double>(k & 1), static_cast<double>(k >> 1)},
                                          corner[k]);
      assert(k == 0 || count == n);
      n = count;
    }
    // The factors of phi_c in fx (and in fy) as coefficients of 1, t: 1 - t or t.
    const double factor[2][2] = {{1, -1}, {0, 1}};
    double gram[4][4];
    std::vector<double> phi_value(4 * static_cast<size_t>(c));
    for (int k = 0; k < 4; ++k) {
      const double *xk = factor[k & 1], *yk = factor[k >> 1];
      for (int l = 0; l < 4; ++l) {
        const double *xl = factor[l & 1], *yl = factor[l >> 1];
        const double x[3] = {xk[0] * xl[0], xk[0] * xl[1] + xk[1] * xl[0], xk[1] * xl[1]};
        const double y[3] = {yk[0] * yl[0], yk[0] * yl[1] + yk[1] * yl[0], yk[1] * yl[1]};
        double sum = 0;
        for (int p = 0; p < 3; ++p) {
          for (int q = 0; q < 3; ++q) sum += x[p] * y[q] * sums.geometry[p][q];
        }
        gram[k][l] = sum;
      }
      for (int ch = 0; ch < c; ++ch) {
        double sum = 0;
        for (int p = 0; p < 2; ++p) {
          for (int q = 0; q < 2; ++q) sum += xk[p] * yk[q] * sums.value[(2 * p + q) * c + ch];
        }
        phi_value[k * c + ch] = sum;
      }
    }
    uint32_t index[kMaxTaps];
    double products[kMaxTaps * kMaxTaps];
    std::vector<double> rhs(static_cast<size_t>(kMaxTaps) * c, 0.0);
    for (int a = 0; a < n; ++a) {
      index[a] = corner[0][a].index;
      for (int k = 1; k < 4; ++k) assert(corner[k][a].index == index[a]);
      for (int b = 0; b < n; ++b) {
        double sum = 0;
        for (int k = 0; k < 4; ++k) {
          for (int l = 0; l < 4; ++l) sum += corner[k][a].weight * gram[k][l] * corner[l][b].weight;
        }
        products[a * kMaxTaps + b] = sum;
      }
      for (int ch = 0; ch < c; ++ch) {
        double sum = 0;
        for (int k = 0; k < 4; ++k) sum += corner[k][a].weight * phi_value[k * c + ch];
        rhs[a * c + ch] = sum;
      }
    }
    equations_.add_block(index, n, products, rhs.data());
  }

  const Target& target_;
  const GridModel& model_;
  const InputTiles& tiles_;
  int channels_;
  NormalEquations equations_;
  std::vector<PatchSums> patches_;  // in the order the walk met them
  std::unordered_map<LocalPoint::Patch, size_t, PatchHash> patch_index_;
  size_t recent_[4] = {SIZE_MAX, SIZE_MAX, SIZE_MAX, SIZE_MAX};
  size_t next_recent_ = 0;
  std::vector<double> row_moments_, block_moments_;
  LocalPointLattice lattice_;
  BlendedBlocks blended_;
};

NormalEquations accumulate(const Target& target, const GridModel& model, TapEvaluation evaluation, int threads) {
  const size_t m = model.support_count();
  const InputTiles tiles(target, m, evaluation == TapEvaluation::kBlocks);
  // Chunks have their own rows only when the grid is small relative to the chunk; otherwise
  // one pass in order keeps memory at O(m).
  const size_t chunk_samples = std::max<size_t>(65536, 4 * m);
  const size_t chunk = (chunk_samples + tiles.samples_per_unit() - 1) / tiles.samples_per_unit();
  return parallel_reduce(
      tiles.unit_count(), chunk, threads, NormalEquations{},
      [&](size_t begin, size_t end) {
        BlockAccumulator acc(target, model, tiles);
        tiles.walk(
            begin, end, [&](const InputTiles::Block& b) { return acc.add_block(b); },
            [&](size_t s) { acc.add_sample(s); });
        return acc.finish();
      },
      [](NormalEquations a, const NormalEquations& b) {
        if (a.empty()) return b;
        a.merge(b);
        return a;
      });
}

}  // namespace

Status least_squares_values(const Target& target, const GridModel& model, TapEvaluation evaluation, int threads,
                            std::vector<float>& values) {
  const size_t m = model.support_count();
  values.resize(m * model.channels());
  const int c = model.channels();
  const NormalEquations equations = accumulate(target, model, evaluation, threads);
  if (equations.empty()) return Status::Invalid("the target has no samples in the domain");
  const auto& rows = equations.rows();
  const auto& rhs = equations.rhs();
  // Regularization: eps times the graph Laplacian of the coupling pattern, plus a tiny ridge so
  // that supports no sample reaches are still determined (pulled to their neighbours).
  double mean_diag = 0;
  for (size_t i = 0; i < m; ++i) {
    for (const auto& e : rows[i]) {
      if (e.first == i) mean_diag += e.second;
    }
  }
  mean_diag = std::max(mean_diag / static_cast<double>(m), 1e-12);
  const double eps = 1e-6 * mean_diag;
  // The ridge target: each support's tap-weighted mean of the samples, sum_s w_i v / sum_s w_i
  // (row i of A^T b over row i of A^T A summed, as the weights of a sample sum to 1), or the
  // target's value at the support where samples hardly reach it. It decides only what the
  // samples and the Laplacian leave open (the ridge is 1e-9 of the mean diagonal).
  std::vector<double> ridge_target(m * c);
  std::vector<float> lookup(c);
  for (size_t i = 0; i < m; ++i) {
    double reach = 0;
    for (const auto& e : rows[i]) reach += e.second;
    if (reach > 1e-6 * mean_diag) {
      for (int ch = 0; ch < c; ++ch) ridge_target[i * c + ch] = rhs[i * c + ch] / reach;
    } else {
      target.lookup(model.support_direction(i), lookup.data());
      for (int ch = 0; ch < c; ++ch) ridge_target[i * c + ch] = lookup[ch];
    }
  }
  std::vector<Eigen::Triplet<double>> triplets;
  for (size_t i = 0; i < m; ++i) {
    double degree = 0;
    for (const auto& [j, w] : rows[i]) {
      triplets.emplace_back(static_cast<int>(i), static_cast<int>(j), w);
      if (j != i) {
        triplets.emplace_back(static_cast<int>(i), static_cast<int>(j), -eps);
        degree += eps;
      }
    }
    triplets.emplace_back(static_cast<int>(i), static_cast<int>(i), degree + 1e-3 * eps);
  }
  Eigen::SparseMatrix<double> normal(static_cast<int>(m), static_cast<int>(m));
  normal.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  solver.compute(normal);
  if (solver.info() != Eigen::Success) return Status::Numerical("least-squares grid fit: factorization failed");
  for (int ch = 0; ch < c; ++ch) {
    Eigen::VectorXd b(static_cast<int>(m));
    for (size_t i = 0; i < m; ++i) b[static_cast<int>(i)] = rhs[i * c + ch] + 1e-3 * eps * ridge_target[i * c + ch];
    const Eigen::VectorXd x = solver.solve(b);
    if (solver.info() != Eigen::Success || !x.allFinite()) {
      return Status::Numerical("least-squares grid fit: solve failed");
    }
    for (size_t i = 0; i < m; ++i) values[i * c + ch] = static_cast<float>(x[static_cast<int>(i)]);
  }
  return Status::Ok();
}

}  // namespace sphc
