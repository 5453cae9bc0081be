// The cube-map parametrization shared by cube images and the cube model (survey Sec. 3.2,
// Listing 2), in the survey's z-up frame. Face f = 2 * major axis + (positive ? 1 : 0):
//   0 = -x, 1 = +x, 2 = -y, 3 = +y, 4 = -z, 5 = +z.
// Within a face, with a the major axis value:
//   x major: u' = -z / a,     v' = y / |a|
//   y major: u' = x / |a|,    v' = -z / a
//   z major: u' = -x / a,     v' = y / |a|
// and (u, v) = (u', v') / 2 + 1/2 in [0, 1]. Texel (i, j) of an n x n face covers
// u in [i/n, (i+1)/n], v in [j/n, (j+1)/n]; storage is face-major, then row j, then column i.
#pragma once

#include <cstddef>

#include "core/tap.h"
#include "core/vec3.h"

namespace sphc {

struct CubeCoord {
  int face = 0;
  double u = 0, v = 0;  // [0, 1]
};

CubeCoord cube_coord(const Vec3& d);
// The unit direction of (face, u, v); u, v may lie outside [0, 1] (the face plane extended).
Vec3 cube_direction(int face, double u, double v);
// Exact solid angle of texel (i, j) on an n x n face.
double cube_texel_solid_angle(int n, int i, int j);

// Bilinear interpolation on a cube map that is continuous across every face edge and corner:
// a texel beyond an edge is the neighbouring face's edge texel at the same position along the
// shared edge; beyond a corner it is the mean of the three texels meeting there.
// Written as taps into texel indices (face * n * n + j * n + i); returns the number of taps
// (at most 4; a corner texel's weight is spread over its three texels).
int cube_bilinear_taps(int n, const Vec3& d, Tap* taps);
// The same in local form (core/tap.h): patch (face, i0, j0), the lower texel of the bilinear
// square holding d (i0, j0 in [-1, n - 1]), and (fx, fy) in it; cube_bilinear_taps(n, d) is
// cube_local_taps(n, cube_local_point(n, d)), and the weights are bilinear in (fx, fy).
LocalPoint cube_local_point(int n, const Vec3& d);
int cube_local_taps(int n, const LocalPoint& p, Tap* taps);

// The neighbour texel of (face, i, j) where i or j (not both) lies one step outside [0, n).
struct CubeTexel {
  int face, i, j;
};
CubeTexel cube_wrap_texel(int n, int face, int i, int j);

}  // namespace sphc
