// Shared geometry of the chart-based grid maps (survey Sec. 3.3, 3.4, 3.6, 3.7): a mapping from
// the domain onto one or more unit-square charts, texel grids on the charts, and a bilinear
// reconstruction that is continuous across every chart border.
//
// Seamless interpolation (survey Sec. 3.2/3.4/3.6 "repeat pixels along borders"): a tap that
// falls one texel outside its chart is resolved to the texel of the neighbouring chart (or, for
// the octahedral fold, the mirrored texel of the same chart) at the same position along the
// shared border. The neighbour is found once per border texel by stepping a quarter texel across
// the border on the sphere and locating that direction, so no model needs adjacency tables.
// At a chart corner where four texels meet the diagonal tap is the fourth texel; where three
// meet (cube-like corners) its weight is shared equally by the three. A border that is the edge
// of the domain (the horizon of a hemisphere map) clamps to the edge texel instead.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/sphere.h"
#include "core/tap.h"

namespace sphc {

// A point of chart `chart`, x and y in [0, 1].
struct ChartPoint {
  int chart = 0;
  double x = 0, y = 0;
};

class ChartMapping {
 public:
  virtual ~ChartMapping() = default;
  virtual int chart_count() const = 0;
  // The chart point of unit direction d (d inside the mapping's domain).
  virtual ChartPoint locate(const Vec3& d) const = 0;
  // The unit direction of a chart point; the inverse of locate() where covers() holds.
  virtual Vec3 position(int chart, double x, double y) const = 0;
  // False where the chart point has no direction (the unused corners of a disc in a square).
  virtual bool covers(int /*chart*/, double /*x*/, double /*y*/) const { return true; }
};

enum class ChartBorder {
  kSeamless,  // borders are shared with other charts (or folded onto the same chart)
  kClamp,     // borders are the edge of the domain
};

// A width x height texel grid on every chart of a mapping. Texel (c, i, j) covers
// x in [i/w, (i+1)/w], y in [j/h, (j+1)/h]; its index is (c * h + j) * w + i.
class TexelAtlas {
 public:
  // Keeps a reference to `mapping`, which must outlive the atlas.
  TexelAtlas(const ChartMapping& mapping, int width, int height, ChartBorder border);

  size_t texel_count() const { return static_cast<size_t>(mapping_->chart_count()) * width_ * height_; }
  uint32_t index(int chart, int i, int j) const {
    return static_cast<uint32_t>((static_cast<size_t>(chart) * height_ + j) * width_ + i);
  }
  // Bilinear taps (at most 4) at a direction or at a chart point; weights >= 0, sum 1.
  int taps(const Vec3& d, Tap* out) const { return taps_at(mapping_->locate(d), out); }
  int taps_at(const ChartPoint& p, Tap* out) const { return local_taps(local_point(p), out); }
  // The same in local form (core/tap.h): patch (chart, i0, j0), the lower texel of the bilinear
  // square holding p (i0 in [-1, width - 1], j0 likewise), and (fx, fy) in it. local_taps()
  // evaluates the patch's bilinear weights at any (fx, fy), also beyond [0, 1].
  LocalPoint local_point(const ChartPoint& p) const;
  int local_taps(const LocalPoint& p, Tap* out) const;
  // The texel (p.chart, *i, *j) of p's largest bilinear tap, i.e. the texel holding p, with
  // taps_at()'s tie rule (the lower texel on a shared texel border). False where that tap lies
  // beyond the chart (p exactly on the chart's low border); callers then resolve it with taps.
  bool largest_tap_at(const ChartPoint& p, int* i, int* j) const {
    const double x = std::clamp(p.x, 0.0, 1.0) * width_ - 0.5, y = std::clamp(p.y, 0.0, 1.0) * height_ - 0.5;
    const int i0 = std::min(static_cast<int>(std::floor(x)), width_ - 1);
    const int j0 = std::min(static_cast<int>(std::floor(y)), height_ - 1);
    *i = x - i0 > 0.5 ? i0 + 1 : i0;
    *j = y - j0 > 0.5 ? j0 + 1 : j0;
    return *i >= 0 && *j >= 0;
  }
  Vec3 texel_direction(size_t index) const;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  uint32_t ghost(int chart, int i, int j) const;  // exactly one of i, j outside the grid
  Vec3 point(int chart, double i, double j) const {
    return mapping_->position(chart, i / width_, j / height_);
  }
  uint32_t texel_at(const Vec3& d) const;

  const ChartMapping* mapping_;
  int width_, height_;
  // Per chart: side 0 (i = -1, by j), 1 (i = w, by j), 2 (j = -1, by i), 3 (j = h, by i).
  std::vector<uint32_t> ghosts_;
  // Per chart and corner (i0 = -1|w, j0 = -1|h): the diagonal texel, or kNoTexel (three meet).
  std::vector<uint32_t> diagonals_;
  static constexpr uint32_t kNoTexel = 0xffffffffu;
};

// Solid angle of the spherical triangle (a, b, c) of unit vectors (Van Oosterom & Strackee).
double spherical_triangle_area(const Vec3& a, const Vec3& b, const Vec3& c);
// Solid angle of the chart rectangle [x0, x1] x [y0, y1] by quadrature: `subdivisions`^2
// sub-rectangles, each split into two spherical triangles (exact for great-circle borders).
// Uncovered sub-rectangles count zero.
double chart_cell_solid_angle(const ChartMapping& mapping, int chart, double x0, double x1, double y0, double y1,
                              int subdivisions);

// The survey's area deviation (Sec. 2.2) approximating its limit: the extreme ratios of cell
// solid angle to the mean over a samples x samples grid on every chart (e.g. 256: the pixels
// of a 256^2-per-chart map). Uncovered cells (covers() false at the centre) count zero, as the
// survey's pixels in a disc's corners do.
struct AreaDeviation {
  double min = 0, max = 0;
};
AreaDeviation limit_area_deviation(const ChartMapping& mapping, double domain_solid_angle, int samples);

}  // namespace sphc
