// The icosahedron and its recursive 4-split, the domain of the spherical wavelets (survey
// Sec. 3.8, Fig. 10, Listing 8).
//
// Contract:
//   - 12 unit vertices (0, +-1, +-phi), (+-1, +-phi, 0), (+-phi, 0, +-1) normalized; 20 faces
//     listed counter-clockwise seen from outside, in a fixed generated order.
//   - A direction d lies in face f when the ray through d meets the flat face triangle; its
//     barycentrics (a, b, c), a + b + c = 1, are those of that flat point (gnomonic projection).
//     They are continuous across face edges: on a shared edge both faces give the same pair.
//   - The 4-split is the flat midpoint split of the face in barycentric coordinates, with the
//     survey's child numbering: child 0 = (V0, M2, M1), 1 = (M2, V1, M0), 2 = (M1, M0, V2),
//     3 = (M0, M1, M2), where M_i is the midpoint of the edge opposite V_i. Because the
//     gnomonic projection maps lines to great circles, every cell of every level is an exact
//     spherical triangle (great-arc edges) whose corners are the normalized flat corners.
//     Level 1 equals the geodesic subdivision; deeper levels differ slightly from recursive
//     geodesic midpoints, and no level has equal-area cells (see docs/wavelets.md).
#pragma once

#include <array>

#include "core/vec3.h"

namespace sphc::icosahedron {

inline constexpr int kVertexCount = 12;
inline constexpr int kFaceCount = 20;

const std::array<Vec3, kVertexCount>& vertices();
const std::array<std::array<int, 3>, kFaceCount>& faces();

struct Barycentric {
  double a = 1.0 / 3, b = 1.0 / 3, c = 1.0 / 3;
};

struct FaceCoord {
  int face = 0;
  Barycentric bary;
};

// The face containing d (unit length) and the barycentrics there. O(faces): every face is
// tested and the one with the largest smallest coordinate wins, so that directions on an edge
// or vertex get a valid face despite rounding. Coordinates are clamped to [0, 1].
FaceCoord locate(const Vec3& d);

// One step down the 4-split (Listing 8's traverse, with the centre-child slip corrected):
// returns the child 0..3 containing the point and replaces `bary` by its barycentrics in
// that child.
int descend(Barycentric& bary);

// A cell of the split as three points in the plane of its primary face (not normalized).
struct FlatTriangle {
  std::array<Vec3, 3> p;
};
FlatTriangle face_triangle(int face);
FlatTriangle child_triangle(const FlatTriangle& t, int child);
// The point of the cell with barycentrics (a, b, c), normalized onto the sphere.
Vec3 direction_at(const FlatTriangle& t, const Barycentric& bary);

// Solid angle of the spherical triangle with corners normalize(a), normalize(b), normalize(c)
// (Van Oosterom and Strackee 1983), in steradians.
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c);
inline double solid_angle(const FlatTriangle& t) { return solid_angle(t.p[0], t.p[1], t.p[2]); }

}  // namespace sphc::icosahedron
