#include <catch2/catch.hpp>

#include <random>

#include "core/sphere.h"
#include "wavelet/icosahedron.h"

namespace sphc {
namespace ico = icosahedron;

TEST_CASE("icosahedron: 20 outward faces tile the sphere", "[wavelet]") {
  double total = 0;
  for (int f = 0; f < ico::kFaceCount; ++f) {
    const ico::FlatTriangle t = ico::face_triangle(f);
    CHECK(dot(cross(t.p[1] - t.p[0], t.p[2] - t.p[0]), t.p[0]) > 0);
    total += ico::solid_angle(t);
    CHECK(ico::solid_angle(t) == Approx(kFourPi / 20).epsilon(1e-12));
  }
  CHECK(total == Approx(kFourPi).epsilon(1e-12));
  // Each vertex in exactly five faces.
  int count[ico::kVertexCount] = {};
  for (const auto& f : ico::faces()) for (int v : f) ++count[v];
  for (int c : count) CHECK(c == 5);
}

TEST_CASE("icosahedron: locate and descend invert direction_at at every level", "[wavelet]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 d = normalize(Vec3(g(rng), g(rng), g(rng)));
    ico::FaceCoord fc = ico::locate(d);
    ico::FlatTriangle t = ico::face_triangle(fc.face);
    REQUIRE(fc.bary.a + fc.bary.b + fc.bary.c == Approx(1.0).epsilon(1e-12));
    CHECK(length(ico::direction_at(t, fc.bary) - d) < 1e-12);
    for (int l = 0; l < 10; ++l) {
      const int c = ico::descend(fc.bary);
      REQUIRE(c >= 0);
      REQUIRE(c < 4);
      t = ico::child_triangle(t, c);
      CHECK(std::min({fc.bary.a, fc.bary.b, fc.bary.c}) >= 0.0);
      CHECK(fc.bary.a + fc.bary.b + fc.bary.c == Approx(1.0).epsilon(1e-9));
    }
    CHECK(length(ico::direction_at(t, fc.bary) - d) < 1e-9);
  }
}

TEST_CASE("icosahedron: children tile their parent but do not have equal areas", "[wavelet]") {
  ico::FlatTriangle t = ico::face_triangle(3);
  double worst_ratio = 1;
  for (int l = 0; l < 6; ++l) {
    double a[4], sum = 0;
    for (int c = 0; c < 4; ++c) sum += a[c] = ico::solid_angle(ico::child_triangle(t, c));
    CHECK(sum == Approx(ico::solid_angle(t)).epsilon(1e-10));
    worst_ratio = std::max(worst_ratio, a[3] / a[0]);
    t = ico::child_triangle(t, l % 4);
  }
  // The centre child of a face is larger than a corner child: Eq. 4's H is not orthonormal
  // with plain means (docs/wavelets.md).
  CHECK(worst_ratio > 1.05);
}
}  // namespace sphc
