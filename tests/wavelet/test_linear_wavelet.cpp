#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/point_sets.h"
#include "wavelet/icosahedron.h"
#include "wavelet/linear_lifting.h"
#include "wavelet_test_util.h"

namespace sphc {
using namespace wavelet_test;
namespace ico = icosahedron;

TEST_CASE("linear wavelet: Eq. 7 index sets are the child edges ending in M_i", "[wavelet]") {
  const ico::FlatTriangle t = ico::face_triangle(0);
  const Vec3 mid[3] = {(t.p[1] + t.p[2]) * 0.5, (t.p[0] + t.p[2]) * 0.5, (t.p[0] + t.p[1]) * 0.5};
  auto touches = [&](int child, int edge, int i) {
    const ico::FlatTriangle c = ico::child_triangle(t, child);
    // Child edge `edge` is opposite child corner `edge`: it joins the other two corners.
    for (int corner = 0; corner < 3; ++corner) {
      if (corner != edge && length(c.p[corner] - mid[i]) < 1e-12) return true;
    }
    return false;
  };
  for (int i = 0; i < 3; ++i) {
    int expected = 0;
    for (int child = 0; child < 3; ++child) for (int edge = 0; edge < 3; ++edge) expected += touches(child, edge, i);
    CHECK(expected == 4);  // exactly the four listed edges among the corner children
    for (const LiftTerm& term : kLiftIncidence[i]) CHECK(touches(term.child, term.edge, i));
  }
}

TEST_CASE("linear wavelet: all coefficients interpolate the finest vertices exactly", "[wavelet]") {
  const SphericalImage image = synthetic_equirect(96, 1, [](const Vec3& d, float* out) {
    out[0] = static_cast<float>(std::sin(3 * d.x) * std::cos(2 * d.y) + d.z - 0.3);
  });
  const Target target(image, Domain::kSphere);
  for (const char* spec : {"wavelet-linear:levels=4,lift=0", "wavelet-linear:levels=4,lift=1"}) {
    auto model = fit_model(spec, target, 0);
    double worst = 0;
    for (const Vec3& d : golden_ratio_points(500)) {
      // Reference: the target's values at the level-4 cell corners, interpolated linearly.
      ico::FaceCoord fc = ico::locate(d);
      ico::FlatTriangle t = ico::face_triangle(fc.face);
      for (int l = 0; l < 4; ++l) t = ico::child_triangle(t, ico::descend(fc.bary));
      float corner[3];
      for (int k = 0; k < 3; ++k) target.lookup(normalize(t.p[k]), &corner[k]);
      const double expected = fc.bary.a * corner[0] + fc.bary.b * corner[1] + fc.bary.c * corner[2];
      float v;
      model->eval(d, &v);
      worst = std::max(worst, std::abs(v - expected));
    }
    INFO(spec);
    CHECK(worst < 1e-5);
  }
}

TEST_CASE("linear wavelet: lifting keeps the integral when details are dropped", "[wavelet]") {
  // A narrow lobe: truncation to a few nodes loses detail; the lifted basis (Eq. 7) should keep
  // the mean close, the unlifted (interpolating) one does not.
  const Vec3 axis = normalize(Vec3(0.3, 0.5, 0.8));
  const SphericalImage image = synthetic_equirect(256, 1, [&](const Vec3& d, float* out) {
    out[0] = static_cast<float>(std::exp(40 * (dot(d, axis) - 1)) * 10 + 0.05);
  });
  const Target target(image, Domain::kSphere);
  double truth = 0;
  for (size_t s = 0; s < target.size(); ++s) truth += target.solid_angle(s) * target.value(s)[0];
  truth /= kFourPi;
  double error[2];
  for (int lift = 0; lift < 2; ++lift) {
    auto model = fit_model("wavelet-linear:levels=6,lift=" + std::to_string(lift), target, 600);
    double mean = 0;
    const auto points = golden_ratio_points(40000);
    for (const Vec3& d : points) {
      float v;
      model->eval(d, &v);
      mean += v;
    }
    error[lift] = std::abs(mean / points.size() - truth);
  }
  INFO("mean error unlifted " << error[0] << ", lifted " << error[1] << ", true mean " << truth);
  CHECK(error[1] < 0.5 * error[0]);
}
}  // namespace sphc
