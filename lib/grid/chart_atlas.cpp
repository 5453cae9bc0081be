#include "grid/chart_atlas.h"

#include <algorithm>
#include <cmath>

namespace sphc {

namespace {

// Rotates v about the unit axis k by angle a (Rodrigues).
Vec3 rotate(const Vec3& v, const Vec3& k, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
}

}  // namespace

TexelAtlas::TexelAtlas(const ChartMapping& mapping, int width, int height, ChartBorder border)
    : mapping_(&mapping), width_(width), height_(height) {
  const int charts = mapping.chart_count();
  const size_t per_chart = 2 * static_cast<size_t>(width + height);
  ghosts_.resize(per_chart * charts);
  diagonals_.assign(4 * static_cast<size_t>(charts), kNoTexel);
  for (int c = 0; c < charts; ++c) {
    uint32_t* g = ghosts_.data() + per_chart * c;
    // Side s, position k along it: the edge texel (ei, ej) and the border point (bi, bj).
    auto resolve = [&](int ei, int ej, double bi, double bj) -> uint32_t {
      const uint32_t own = index(c, ei, ej);
      if (border == ChartBorder::kClamp) return own;
      const Vec3 edge = point(c, bi, bj);
      const Vec3 inside = point(c, ei + 0.5, ej + 0.5);
      // Half a texel back inside is (edge - inside); half of that beyond the edge is a quarter
      // texel into the neighbour's edge texel at the same position along the border.
      return texel_at(normalize(edge + (edge - inside) * 0.5));
    };
    for (int j = 0; j < height; ++j) {
      g[j] = resolve(0, j, 0, j + 0.5);
      g[height + j] = resolve(width - 1, j, width, j + 0.5);
    }
    for (int i = 0; i < width; ++i) {
      g[2 * height + i] = resolve(i, 0, i + 0.5, 0);
      g[2 * height + width + i] = resolve(i, height - 1, i + 0.5, height);
    }
    if (border == ChartBorder::kClamp) continue;
    for (int corner = 0; corner < 4; ++corner) {
      const int ci = (corner & 1) ? width - 1 : 0, cj = (corner & 2) ? height - 1 : 0;
      const int oi = (corner & 1) ? width : -1, oj = (corner & 2) ? height : -1;
      const uint32_t known[3] = {index(c, ci, cj), ghost(c, oi, cj), ghost(c, ci, oj)};
      const Vec3 p = point(c, (corner & 1) ? width : 0, (corner & 2) ? height : 0);
      const Vec3 centre = point(c, ci + 0.5, cj + 0.5);
      Vec3 offset = centre - p;
      offset = (offset - p * dot(offset, p)) * 0.5;  // tangent, a quarter of the texel diagonal
      std::vector<uint32_t> extra;
      for (int k = 0; k < 16; ++k) {
        const uint32_t t = texel_at(normalize(p + rotate(offset, p, (k + 0.5) * kTwoPi / 16)));
        if (std::find(known, known + 3, t) == known + 3 && std::find(extra.begin(), extra.end(), t) == extra.end()) {
          extra.push_back(t);
        }
      }
      if (extra.size() == 1) diagonals_[4 * static_cast<size_t>(c) + corner] = extra[0];
    }
  }
}

uint32_t TexelAtlas::texel_at(const Vec3& d) const {
  const ChartPoint q = mapping_->locate(d);
  const int i = std::clamp(static_cast<int>(q.x * width_), 0, width_ - 1);
  const int j = std::clamp(static_cast<int>(q.y * height_), 0, height_ - 1);
  return index(q.chart, i, j);
}

uint32_t TexelAtlas::ghost(int chart, int i, int j) const {
  const uint32_t* g = ghosts_.data() + 2 * static_cast<size_t>(width_ + height_) * chart;
  if (i < 0) return g[j];
  if (i >= width_) return g[height_ + j];
  if (j < 0) return g[2 * height_ + i];
  return g[2 * height_ + width_ + i];
}

LocalPoint TexelAtlas::local_point(const ChartPoint& p) const {
  const double x = std::clamp(p.x, 0.0, 1.0) * width_ - 0.5, y = std::clamp(p.y, 0.0, 1.0) * height_ - 0.5;
  const int i0 = std::min(static_cast<int>(std::floor(x)), width_ - 1);
  const int j0 = std::min(static_cast<int>(std::floor(y)), height_ - 1);
  return {{p.chart, i0, j0}, x - i0, y - j0};
}

int TexelAtlas::local_taps(const LocalPoint& p, Tap* out) const {
  const int i0 = p.patch.i, j0 = p.patch.j;
  const double fx = p.fx, fy = p.fy;
  const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  int count = 0;
  double shared = 0;
  for (int k = 0; k < 4; ++k) {
    const int i = i0 + (k & 1), j = j0 + (k >> 1);
    const bool out_i = i < 0 || i >= width_, out_j = j < 0 || j >= height_;
    uint32_t t;
    if (out_i && out_j) {
      const int corner = (i >= width_ ? 1 : 0) | (j >= height_ ? 2 : 0);
      t = diagonals_.empty() ? kNoTexel : diagonals_[4 * static_cast<size_t>(p.patch.chart) + corner];
      if (t == kNoTexel) {
        // Clamped borders: the corner texel; seamless three-texel corners: shared equally.
        shared += w[k];
        continue;
      }
    } else if (out_i || out_j) {
      t = ghost(p.patch.chart, i, j);
    } else {
      t = index(p.patch.chart, i, j);
    }
    out[count++] = Tap{t, w[k]};
  }
  if (shared != 0) {  // not > 0: the weights stay bilinear beyond the patch (local_taps)
    for (int k = 0; k < count; ++k) out[k].weight += shared / count;
  }
  return count;
}

Vec3 TexelAtlas::texel_direction(size_t index) const {
  const size_t per_chart = static_cast<size_t>(width_) * height_;
  const int c = static_cast<int>(index / per_chart);
  const int j = static_cast<int>(index % per_chart / width_), i = static_cast<int>(index % width_);
  return point(c, i + 0.5, j + 0.5);
}

double spherical_triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double numerator = std::abs(dot(a, cross(b, c)));
  const double denominator = 1.0 + dot(a, b) + dot(b, c) + dot(c, a);
  return 2.0 * std::atan2(numerator, denominator);
}

double chart_cell_solid_angle(const ChartMapping& mapping, int chart, double x0, double x1, double y0, double y1,
                              int subdivisions) {
  double total = 0;
  const int m = subdivisions;
  for (int b = 0; b < m; ++b) {
    for (int a = 0; a < m; ++a) {
      const double xa = x0 + (x1 - x0) * a / m, xb = x0 + (x1 - x0) * (a + 1) / m;
      const double ya = y0 + (y1 - y0) * b / m, yb = y0 + (y1 - y0) * (b + 1) / m;
      if (!mapping.covers(chart, 0.5 * (xa + xb), 0.5 * (ya + yb))) continue;
      const Vec3 p00 = mapping.position(chart, xa, ya), p10 = mapping.position(chart, xb, ya);
      const Vec3 p01 = mapping.position(chart, xa, yb), p11 = mapping.position(chart, xb, yb);
      total += spherical_triangle_area(p00, p10, p11) + spherical_triangle_area(p00, p11, p01);
    }
  }
  return total;
}

AreaDeviation limit_area_deviation(const ChartMapping& mapping, double domain_solid_angle, int samples) {
  // Cells of a samples x samples grid: their solid angle (two spherical triangles; the cell
  // sides are nearly great circles at this size) over the mean. Cells rather than a Jacobian
  // because several maps are not differentiable on lines (concentric diagonals, poles, folds).
  const double mean = domain_solid_angle / mapping.chart_count() / (static_cast<double>(samples) * samples);
  AreaDeviation result{1e300, 0};
  for (int c = 0; c < mapping.chart_count(); ++c) {
    for (int b = 0; b < samples; ++b) {
      for (int a = 0; a < samples; ++a) {
        const double x0 = static_cast<double>(a) / samples, x1 = static_cast<double>(a + 1) / samples;
        const double y0 = static_cast<double>(b) / samples, y1 = static_cast<double>(b + 1) / samples;
        const double ratio = chart_cell_solid_angle(mapping, c, x0, x1, y0, y1, 4) / mean;
        result.min = std::min(result.min, ratio);
        result.max = std::max(result.max, ratio);
      }
    }
  }
  return result;
}

}  // namespace sphc
