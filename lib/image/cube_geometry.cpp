#include "image/cube_geometry.h"

#include <algorithm>
#include <cmath>

namespace sphc {

CubeCoord cube_coord(const Vec3& d) {
  const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  CubeCoord c;
  double pu, pv;
  if (ax >= ay && ax >= az) {
    c.face = d.x > 0 ? 1 : 0;
    pu = -d.z / d.x;
    pv = d.y / ax;
  } else if (ay >= az) {
    c.face = d.y > 0 ? 3 : 2;
    pu = d.x / ay;
    pv = -d.z / d.y;
  } else {
    c.face = d.z > 0 ? 5 : 4;
    pu = -d.x / d.z;
    pv = d.y / az;
  }
  c.u = std::clamp(pu * 0.5 + 0.5, 0.0, 1.0);
  c.v = std::clamp(pv * 0.5 + 0.5, 0.0, 1.0);
  return c;
}

Vec3 cube_direction(int face, double u, double v) {
  const double pu = 2.0 * u - 1.0, pv = 2.0 * v - 1.0;
  const double s = (face & 1) ? 1.0 : -1.0;  // sign of the major axis
  Vec3 p;
  switch (face >> 1) {
    case 0: p = Vec3(s, pv, -pu * s); break;   // u' = -z/a => z = -u' a
    case 1: p = Vec3(pu, s, -pv * s); break;   // v' = -z/a => z = -v' a
    default: p = Vec3(-pu * s, pv, s); break;  // u' = -x/a => x = -u' a
  }
  return normalize(p);
}

namespace {
// Solid angle of the face-plane rectangle [0, x] x [0, y] seen from the centre (unit distance).
double area_element(double x, double y) { return std::atan2(x * y, std::sqrt(x * x + y * y + 1.0)); }
}  // namespace

double cube_texel_solid_angle(int n, int i, int j) {
  const double x0 = 2.0 * i / n - 1.0, x1 = 2.0 * (i + 1) / n - 1.0;
  const double y0 = 2.0 * j / n - 1.0, y1 = 2.0 * (j + 1) / n - 1.0;
  return area_element(x0, y0) - area_element(x0, y1) - area_element(x1, y0) + area_element(x1, y1);
}

CubeTexel cube_wrap_texel(int n, int face, int i, int j) {
  // The point on the shared edge at this texel's position along the edge, nudged just past the
  // edge, lands in the neighbour's edge texel at the same along-edge position.
  const double along_eps = 1e-9;
  double u = (i + 0.5) / n, v = (j + 0.5) / n;
  if (i < 0) u = -along_eps;
  if (i >= n) u = 1.0 + along_eps;
  if (j < 0) v = -along_eps;
  if (j >= n) v = 1.0 + along_eps;
  const CubeCoord c = cube_coord(cube_direction(face, u, v));
  return {c.face, std::min(n - 1, static_cast<int>(c.u * n)), std::min(n - 1, static_cast<int>(c.v * n))};
}

LocalPoint cube_local_point(int n, const Vec3& d) {
  const CubeCoord c = cube_coord(d);
  const double x = c.u * n - 0.5, y = c.v * n - 0.5;
  const int i0 = static_cast<int>(std::floor(x)), j0 = static_cast<int>(std::floor(y));
  return {{c.face, i0, j0}, x - i0, y - j0};
}

int cube_local_taps(int n, const LocalPoint& p, Tap* taps) {
  const int face = p.patch.chart, i0 = p.patch.i, j0 = p.patch.j;
  const double fx = p.fx, fy = p.fy;
  const int di[4] = {0, 1, 0, 1}, dj[4] = {0, 0, 1, 1};
  const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  int count = 0;
  double corner_weight = 0;
  for (int k = 0; k < 4; ++k) {
    const int i = i0 + di[k], j = j0 + dj[k];
    const bool out_i = i < 0 || i >= n, out_j = j < 0 || j >= n;
    if (out_i && out_j) {
      corner_weight = w[k];  // the mean of the three texels meeting at the corner
      continue;
    }
    CubeTexel t{face, i, j};
    if (out_i || out_j) t = cube_wrap_texel(n, face, i, j);
    taps[count++] = Tap{static_cast<uint32_t>((static_cast<size_t>(t.face) * n + t.j) * n + t.i), w[k]};
  }
  if (corner_weight != 0) {
    for (int k = 0; k < count; ++k) taps[k].weight += corner_weight / count;
  }
  return count;
}

int cube_bilinear_taps(int n, const Vec3& d, Tap* taps) { return cube_local_taps(n, cube_local_point(n, d), taps); }

}  // namespace sphc
