#include "wavelet/icosahedron.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sphc::icosahedron {
namespace {

struct Geometry {
  std::array<Vec3, kVertexCount> vertices;
  std::array<std::array<int, 3>, kFaceCount> faces;
  // Per face, the rows of the inverse of the matrix [V0 V1 V2]: d = M (a, b, c)^T.
  std::array<std::array<Vec3, 3>, kFaceCount> inverse_rows;
};

Geometry build() {
  Geometry g;
  const double phi = std::numbers::phi;
  int n = 0;
  for (int s1 : {-1, 1}) {
    for (int s2 : {-1, 1}) {
      g.vertices[n++] = normalize(Vec3(0, s1, s2 * phi));
      g.vertices[n++] = normalize(Vec3(s1, s2 * phi, 0));
      g.vertices[n++] = normalize(Vec3(s2 * phi, 0, s1));
    }
  }
  // Faces are the vertex triples at mutual edge distance; generating them avoids a hand-typed
  // table. Edge length of the unit icosahedron: 1 / sin(2 pi / 5).
  const double edge = 1.0 / std::sin(2.0 * std::numbers::pi / 5.0);
  auto adjacent = [&](int i, int j) { return std::abs(length(g.vertices[i] - g.vertices[j]) - edge) < 1e-9; };
  int f = 0;
  for (int i = 0; i < kVertexCount; ++i) {
    for (int j = i + 1; j < kVertexCount; ++j) {
      for (int k = j + 1; k < kVertexCount; ++k) {
        if (!adjacent(i, j) || !adjacent(j, k) || !adjacent(i, k)) continue;
        const Vec3 &a = g.vertices[i], &b = g.vertices[j], &c = g.vertices[k];
        if (dot(cross(b - a, c - a), a) > 0) g.faces[f++] = {i, j, k};
        else g.faces[f++] = {i, k, j};
      }
    }
  }
  for (int face = 0; face < kFaceCount; ++face) {
    const Vec3 &a = g.vertices[g.faces[face][0]], &b = g.vertices[g.faces[face][1]],
               &c = g.vertices[g.faces[face][2]];
    // Inverse of the column matrix [a b c]: rows are (b x c, c x a, a x b) / det.
    const double det = dot(a, cross(b, c));
    g.inverse_rows[face] = {cross(b, c) / det, cross(c, a) / det, cross(a, b) / det};
  }
  return g;
}

const Geometry& geometry() {
  static const Geometry g = build();
  return g;
}

}  // namespace

const std::array<Vec3, kVertexCount>& vertices() { return geometry().vertices; }
const std::array<std::array<int, 3>, kFaceCount>& faces() { return geometry().faces; }

FaceCoord locate(const Vec3& d) {
  const Geometry& g = geometry();
  FaceCoord best;
  double best_min = -1e300;
  for (int f = 0; f < kFaceCount; ++f) {
    const auto& r = g.inverse_rows[f];
    const double a = dot(r[0], d), b = dot(r[1], d), c = dot(r[2], d);
    const double lowest = std::min({a, b, c});
    const double sum = a + b + c;  // > 0 for the faces the ray meets from the front
    if (sum <= 0) continue;
    const double relative = lowest / sum;
    if (relative > best_min) {
      best_min = relative;
      best.face = f;
      best.bary = {a / sum, b / sum, c / sum};
    }
  }
  Barycentric& q = best.bary;
  q.a = std::clamp(q.a, 0.0, 1.0);
  q.b = std::clamp(q.b, 0.0, 1.0);
  q.c = std::clamp(q.c, 0.0, 1.0);
  return best;
}

int descend(Barycentric& bary) {
  // Listing 8: scaling by the float just below 2 keeps x in {0, 1} for a coordinate of 1.
  static const double kBelowTwo = std::nextafter(2.0, 0.0);
  const double sa = kBelowTwo * bary.a, sb = kBelowTwo * bary.b, sc = kBelowTwo * bary.c;
  const int x = static_cast<int>(sa), y = static_cast<int>(sb), z = static_cast<int>(sc);
  const double fa = sa - x, fb = sb - y, fc = sc - z;
  const int child = (1 - x) * (1 + (1 - y) * (1 + (1 - z)));
  if (child == 3) {
    // Centre child (M0, M1, M2): its coordinates are one minus the doubled ones. Listing 8
    // writes this on the parent's (alpha, beta, gamma); it must act on the child's.
    bary = {1.0 - fa, 1.0 - fb, 1.0 - fc};
  } else {
    bary = {fa, fb, fc};
  }
  // Points exactly on an inner edge can leave a coordinate at -0 or 1 + ulp.
  bary.a = std::clamp(bary.a, 0.0, 1.0);
  bary.b = std::clamp(bary.b, 0.0, 1.0);
  bary.c = std::clamp(bary.c, 0.0, 1.0);
  return child;
}

FlatTriangle face_triangle(int face) {
  const auto& g = geometry();
  return {{g.vertices[g.faces[face][0]], g.vertices[g.faces[face][1]], g.vertices[g.faces[face][2]]}};
}

FlatTriangle child_triangle(const FlatTriangle& t, int child) {
  const Vec3 m0 = (t.p[1] + t.p[2]) * 0.5, m1 = (t.p[0] + t.p[2]) * 0.5, m2 = (t.p[0] + t.p[1]) * 0.5;
  switch (child) {
    case 0: return {{t.p[0], m2, m1}};
    case 1: return {{m2, t.p[1], m0}};
    case 2: return {{m1, m0, t.p[2]}};
    default: return {{m0, m1, m2}};
  }
}

Vec3 direction_at(const FlatTriangle& t, const Barycentric& q) {
  return normalize(t.p[0] * q.a + t.p[1] * q.b + t.p[2] * q.c);
}

double solid_angle(const Vec3& a0, const Vec3& b0, const Vec3& c0) {
  const Vec3 a = normalize(a0), b = normalize(b0), c = normalize(c0);
  const double numerator = std::abs(dot(a, cross(b, c)));
  const double denominator = 1.0 + dot(a, b) + dot(b, c) + dot(c, a);
  return 2.0 * std::atan2(numerator, denominator);
}

}  // namespace sphc::icosahedron
