// core/point_sets.h: Golden-ratio and Hammersley sets (survey Sec. 5.3, Eq. 20) are uniform,
// and the (i + 1/2)/n correction of Eq. 20 recorded in docs/errata.md is needed.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/point_sets.h"

using namespace sphc;

namespace {

using PointSet = std::function<std::vector<Vec3>(int, Domain)>;

// The survey's literal Eq. 20: xi_i = i / n.
std::vector<Vec3> survey_golden_ratio_points(int n) {
  std::vector<Vec3> points;
  const double golden = (1.0 + std::sqrt(5.0)) / 2.0;
  for (int i = 0; i < n; ++i) {
    const double theta = std::acos(1.0 - 2.0 * i / n), phi = kTwoPi * std::fmod(golden * i, 1.0);
    points.push_back(from_spherical(theta, phi));
  }
  return points;
}

size_t count_in_cap(const std::vector<Vec3>& points, const Vec3& axis, double cos_radius) {
  return static_cast<size_t>(std::count_if(points.begin(), points.end(),
                                           [&](const Vec3& p) { return dot(p, axis) > cos_radius; }));
}

double min_pairwise_distance(const std::vector<Vec3>& points) {
  double best = 1e300;
  for (size_t a = 0; a < points.size(); ++a) {
    for (size_t b = a + 1; b < points.size(); ++b) best = std::min(best, length(points[a] - points[b]));
  }
  return best;
}

}  // namespace

TEST_CASE("point sets are unit vectors in the domain with the requested count", "[core]") {
  for (const PointSet& set : {PointSet(static_cast<std::vector<Vec3> (*)(int, Domain)>(golden_ratio_points)),
                              PointSet(static_cast<std::vector<Vec3> (*)(int, Domain)>(hammersley_points))}) {
    for (Domain domain : {Domain::kSphere, Domain::kHemisphere}) {
      for (int n : {1, 2, 7, 100, 1000}) {
        const auto points = set(n, domain);
        REQUIRE(points.size() == static_cast<size_t>(n));
        for (const Vec3& p : points) {
          CHECK(std::abs(length(p) - 1) < 1e-14);
          CHECK(in_domain(domain, p));
        }
      }
      CHECK(set(0, domain).empty());
      CHECK(set(-3, domain).empty());
    }
  }
  const auto same = [](const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                      [](const Vec3& p, const Vec3& q) { return p.x == q.x && p.y == q.y && p.z == q.z; });
  };
  CHECK(same(golden_ratio_points(50), golden_ratio_points(50, Domain::kSphere)));
  CHECK(same(hammersley_points(50), hammersley_points(50, Domain::kSphere)));
  CHECK(radical_inverse_base2(1) == 0.5);
  CHECK(radical_inverse_base2(6) == 0.375);  // 110b -> 0.011b
}

TEST_CASE("point sets are uniform: cap counts follow the area", "[core]") {
  const int n = 4000;
  for (Domain domain : {Domain::kSphere, Domain::kHemisphere}) {
    const double total = domain_solid_angle(domain);
    for (const auto& points : {golden_ratio_points(n, domain), hammersley_points(n, domain)}) {
      // Caps of radius 25 degrees around many axes, fully inside the domain.
      const double cos_r = std::cos(25.0 * kPi / 180.0);
      const double expected = n * kTwoPi * (1 - cos_r) / total;  // ~ 374 on the sphere
      double worst = 0;
      for (const Vec3& axis : golden_ratio_points(200, Domain::kSphere)) {
        if (domain == Domain::kHemisphere && axis.z < std::sin(25.0 * kPi / 180.0)) continue;
        const double got = static_cast<double>(count_in_cap(points, axis, cos_r));
        worst = std::max(worst, std::abs(got - expected) / expected);
      }
      // Random points would deviate by ~3/sqrt(374) = 16% somewhere; a low-discrepancy set by far less.
      CHECK(worst < 0.05);
      // Latitude bands of equal area hold equal counts.
      const int bands = 20;
      std::vector<int> count(bands, 0);
      const double z_lo = domain == Domain::kSphere ? -1.0 : 0.0;
      for (const Vec3& p : points) count[std::min(bands - 1, static_cast<int>((p.z - z_lo) / (1 - z_lo) * bands))]++;
      for (int c : count) CHECK(c == Approx(n / bands).margin(2));
    }
  }
}

TEST_CASE("golden-ratio points are well separated, better than Hammersley", "[core]") {
  // For n points with equal areas 4 pi / n, a hexagonal packing has nearest distances of about
  // sqrt(8 pi / (sqrt(3) n)); a good set keeps a fair fraction of that.
  for (int n : {100, 500, 1500}) {
    const double ideal = std::sqrt(8 * kPi / (std::sqrt(3.0) * n));
    const double golden = min_pairwise_distance(golden_ratio_points(n));
    const double hammersley = min_pairwise_distance(hammersley_points(n));
    INFO("n = " << n << ": golden " << golden / ideal << ", hammersley " << hammersley / ideal << " of ideal");
    CHECK(golden > 0.5 * ideal);
    CHECK(hammersley > 0.0);
    // The survey's claim (Sec. 5.3) that Golden-ratio sets are better distributed: Hammersley's
    // radical inverse puts some consecutive points almost on top of each other.
    CHECK(golden > 2 * hammersley);
  }
}

TEST_CASE("Eq. 20 needs xi = (i + 1/2)/n: with i/n a pole is hit and the other cap is empty", "[core]") {
  // A polar cap of area 4 pi / n, z > 1 - 2/n (or z < -1 + 2/n), should hold one point.
  for (int n : {10, 64, 100, 1000, 4096}) {
    INFO("n = " << n);
    const double edge = 1.0 - 2.0 / n + 1e-9;  // open caps: a point on the rim is outside
    const auto survey = survey_golden_ratio_points(n);
    CHECK(survey[0].z == 1.0);  // point 0 sits exactly on the north pole
    CHECK(count_in_cap(survey, {0, 0, 1}, edge) == 1);
    CHECK(count_in_cap(survey, {0, 0, -1}, edge) == 0);  // the south cap is empty
    CHECK(survey[n - 1].z == Approx(-1.0 + 2.0 / n));  // the southmost point is on its rim
    // The whole set is shifted north by half a row: its mean z is 1/n instead of 0.
    double mean_z = 0;
    for (const Vec3& p : survey) mean_z += p.z / n;
    CHECK(mean_z == Approx(1.0 / n).epsilon(1e-9));

    const auto corrected = golden_ratio_points(n);
    CHECK(count_in_cap(corrected, {0, 0, 1}, edge) == 1);
    CHECK(count_in_cap(corrected, {0, 0, -1}, edge) == 1);
    CHECK(corrected[0].z < 1.0);
    double mean_corrected = 0;
    for (const Vec3& p : corrected) mean_corrected += p.z / n;
    CHECK(std::abs(mean_corrected) < 1e-12);
    // Symmetric: point i mirrors point n-1-i in z.
    CHECK(corrected[0].z == Approx(-corrected[n - 1].z).margin(1e-15));
  }
}
