// The grid family (survey Sec. 3): support values at fixed positions, reconstructed by
// interpolation. A grid model only says where its supports are and how a direction
// interpolates them (taps); fitting, evaluation and storage are shared here.
//
// Fitting, `fit=area|lsq`:
//   area  the survey's resampling: each support becomes the solid-angle-weighted mean of the
//         target samples in its cell (cell(): the samples whose largest tap is that support); a
//         support with no sample takes the target's value at its own direction. O(|S|), one
//         cell() per sample: models override cell() with a direct computation, because the
//         full taps (seam resolution, weights) cost several times a pass over the samples.
//   lsq   the least-squares support values under the model's own interpolation, minimizing the
//         RMSE the metrics report: sparse normal equations (A^T A + eps L) x = A^T b, solved by
//         a sparse Cholesky factorization; the small graph-Laplacian term eps L only decides
//         supports the samples do not determine (e.g. below the horizon on the hemisphere).
//         On tiled inputs A^T A and A^T b come from closed-form block sums, not from taps() per
//         sample (grid/least_squares.h, which states what that changes).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/tap.h"
#include "grid/chart_atlas.h"
#include "model/model.h"
#include "model/params.h"

namespace sphc {

enum class GridFit { kArea, kLeastSquares };

// The local form chart-wide (GridModel::chart_grid), for fits that walk the input in blocks
// larger than a patch (grid/least_squares.h): the local points of one chart (chart(p.patch))
// are fx = X - p.patch.i, fy = Y - p.patch.j for coordinates (X, Y) that are continuous across
// the chart, and p.patch is patch_at(chart, X, Y): the unit square (floor X, floor Y), clamped to
// the chart's patches, or for kTriangles its lower or upper triangle (by fx + fy). The patch
// borders are thus the lines X = k and Y = k (and X + Y = k for kTriangles). Beyond the chart
// (a block's bulge) patch_at() gives the clamped patch, whose weights continue there. Where a
// chart's border is folded onto itself (the octahedral map), directions on either side of the
// fold lie far apart in (X, Y): users must not interpolate across it unchecked.
class ChartGrid {
 public:
  enum class Shape { kSquares, kTriangles };
  virtual ~ChartGrid() = default;
  virtual Shape shape() const = 0;
  virtual int chart(const LocalPoint::Patch& p) const = 0;
  virtual LocalPoint::Patch patch_at(int chart, double x, double y) const = 0;
};

// The chart grid of the local points of a TexelAtlas (patches: bilinear texel squares).
class AtlasChartGrid final : public ChartGrid {
 public:
  // Keeps a reference to `atlas`, which must outlive this.
  explicit AtlasChartGrid(const TexelAtlas& atlas) : atlas_(atlas) {}
  Shape shape() const override { return Shape::kSquares; }
  int chart(const LocalPoint::Patch& p) const override { return p.chart; }
  LocalPoint::Patch patch_at(int chart, double x, double y) const override {
    return {chart, std::clamp(static_cast<int>(std::floor(x)), -1, atlas_.width() - 1),
            std::clamp(static_cast<int>(std::floor(y)), -1, atlas_.height() - 1)};
  }

 private:
  const TexelAtlas& atlas_;
};

class GridModel : public Model {
 public:
  GridModel(ModelContext context, GridFit fit_method) : Model(context), fit_method_(fit_method) {}

  Status fit(const Target& target, const FitOptions& options, FitSummary* summary) override;
  void eval(const Vec3& d, float* out) const override;
  void write_payload(format::ByteWriter& w) const override;
  Status read_payload(format::ByteReader& r) override;
  nlohmann::json describe() const override;
  size_t stored_value_count() const override { return support_count() * channels(); }

  virtual size_t support_count() const = 0;
  // The interpolation at d: writes up to kMaxTaps taps whose weights sum to 1, returns the count.
  virtual int taps(const Vec3& d, Tap* out) const = 0;
  // The interpolation in local form (core/tap.h), for fits that walk the input in blocks
  // (grid/least_squares.h). Where local_point(d, &p) holds, taps(d) are local_taps(p); within
  // one patch local_taps() has fixed indices and weights bilinear in (fx, fy), by one formula
  // that also holds beyond the patch, so the weights anywhere in a patch follow from those at
  // its four unit corners (fx, fy in {0, 1}). False where the model has no local form at d
  // (the hemisphere pair's blend band); such samples take blended_local_point() or taps().
  virtual bool local_point(const Vec3& d, LocalPoint* p) const = 0;
  virtual int local_taps(const LocalPoint& p, Tap* out) const = 0;
  // The local form chart-wide (ChartGrid above), or null where the model has none.
  virtual const ChartGrid* chart_grid() const { return nullptr; }
  // Where local_point() is false, the interpolation may still be a blend of two local forms
  // (core/tap.h; the hemisphere pair's band, where both charts contribute): where
  // blended_local_point(d, &p) holds, taps(d) are blended_taps(p). Within one piece (p.piece and
  // both patches the same) p.blend and both points' (fx, fy) are smooth functions of d, so that
  // the block sums may interpolate them over a block whose corners lie in one piece, as they do
  // the local coordinates of one patch (grid/blended_blocks.h). The default: no blend anywhere.
  virtual bool blended_local_point(const Vec3& /*d*/, BlendedLocalPoint* /*p*/) const { return false; }
  // local_taps(p.first) weighted p.blend, then local_taps(p.second) weighted 1 - p.blend.
  int blended_taps(const BlendedLocalPoint& p, Tap* out) const {
    const int first = local_taps(p.first, out);
    for (int k = 0; k < first; ++k) out[k].weight *= p.blend;
    const int second = local_taps(p.second, out + first);
    for (int k = first; k < first + second; ++k) out[k].weight *= 1 - p.blend;
    return first + second;
  }
  // The support whose cell holds d: the support of d's largest tap (ties: the first of taps()).
  // The default evaluates taps(); overrides must return the same support (the family test
  // checks it) and exist only to be faster.
  virtual uint32_t cell(const Vec3& d) const;
  // False for a cell that need not be convex in its chart (the polar grids' pole cells, whose
  // border with the first row the interpolation weights notch): the area fit's block walk then
  // looks at a block's whole border before giving the block to it (grid/cell_walk.h).
  virtual bool convex_cell(uint32_t /*cell*/) const { return true; }
  // A direction inside the support's cell (used for supports without samples).
  virtual Vec3 support_direction(size_t index) const = 0;

  GridFit fit_method() const { return fit_method_; }
  std::string fit_name() const { return fit_method_ == GridFit::kArea ? "area" : "lsq"; }
  const std::vector<float>& values() const { return values_; }
  std::vector<float>& values() { return values_; }

 protected:
  // cell() of a model whose taps at d are atlas.taps_at(p): the atlas's largest tap, or the
  // default cell() where that tap lies beyond the chart.
  uint32_t atlas_cell(const TexelAtlas& atlas, const ChartPoint& p, const Vec3& d) const {
    int i, j;
    return atlas.largest_tap_at(p, &i, &j) ? atlas.index(p.chart, i, j) : GridModel::cell(d);
  }
  // Support values are allocated by fit() and read_payload() only, so that decoding a hostile
  // config cannot allocate more than the payload's size justifies.
  void allocate() { values_.assign(support_count() * channels(), 0.0f); }

 private:
  Status fit_area(const Target& target, const FitOptions& options);
  // Quantized storage (grid_quantized.cpp): closed-loop DPCM of the support values.
  bool quantized() const { return context().precision == Precision::kQuantized; }
  Status quantize_to_budget(FitSummary* summary);
  Status read_quantized(format::ByteReader& r);

  GridFit fit_method_;
  std::vector<float> values_;
  uint16_t step_code_ = 0;
  std::vector<uint8_t> coded_;
};

// Sets family.create and family.decode for a grid whose resolution is one integer n in
// [1, max_size]: `size=N` explicitly, else the largest n within the budget; the config is n as
// a varint; `size_noun` names n in errors ("face size"). `make` builds the unfitted model.
struct ModelFamily;
using SizedGridMaker = std::function<std::unique_ptr<Model>(const ModelContext&, GridFit, int n)>;
void set_sized_grid_factory(ModelFamily& family, int max_size, const std::string& size_noun, SizedGridMaker make);

// Reads `fit=area|lsq` (default area).
GridFit read_grid_fit(ModelParams& params);
// The ParamInfo of `fit`, shared by every grid family.
struct ParamInfo;
ParamInfo grid_fit_param();

}  // namespace sphc
