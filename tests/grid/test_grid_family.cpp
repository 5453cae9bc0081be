// Properties every grid model must have, checked on every registered grid family and variant
// (the way pbrt tests all its filters in one loop).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "codec/codec.h"
#include "grid/cell_walk.h"
#include "grid/grid_test_util.h"
#include "target/target.h"

namespace sphc {
namespace {

using grid_test::all_grid_variants;
using grid_test::make_grid;
using grid_test::random_direction;

// Directions on which grid maps have their seams and singularities.
std::vector<Vec3> special_directions() {
  std::vector<Vec3> dirs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  for (double z : {2.0 / 3.0, -2.0 / 3.0, 0.0, 1e-9, -1e-9, -1e-3}) {  // HEALPix/Isocube zones, folds
    for (int k = 0; k < 16; ++k) {
      const double phi = k * kPi / 8, r = std::sqrt(1 - z * z);
      dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
  }
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      for (double sz : {-1.0, 1.0}) dirs.push_back(normalize(Vec3(sx, sy, sz)));  // cube corners
      dirs.push_back(normalize(Vec3(sx, sy, 0)));                                  // cube edges
      dirs.push_back(normalize(Vec3(sx, 0, sy)));
      dirs.push_back(normalize(Vec3(0, sx, sy)));
    }
  }
  dirs.push_back(normalize(Vec3(1e-12, 0, 1)));  // next to the poles
  dirs.push_back(normalize(Vec3(0, -1e-12, -1)));
  return dirs;
}

// The special directions, 3000 random ones, and the pixel centres of the usual inputs.
std::vector<Vec3> directions_with_pixel_centres(std::mt19937_64& rng) {
  auto dirs = special_directions();
  for (int k = 0; k < 3000; ++k) dirs.push_back(random_direction(rng));
  for (const SphericalImage& image : {SphericalImage::cube(32, 1), SphericalImage::equirect(128, 64, 1)}) {
    for (size_t p = 0; p < image.pixel_count(); ++p) dirs.push_back(image.pixel_direction(p));
  }
  return dirs;
}

}  // namespace

TEST_CASE("every grid model: taps are convex combinations of valid supports", "[grid]") {
  std::mt19937_64 rng(1);
  auto dirs = special_directions();
  for (int k = 0; k < 2000; ++k) dirs.push_back(random_direction(rng));
  for (const auto& v : all_grid_variants()) {
    for (size_t budget : {300u, 4096u}) {
      auto model = make_grid(v, budget);
      if (!model) continue;  // smallest configuration over 300 bytes
      INFO(model->spec() << " on the " << to_string(v.domain));
      for (const Vec3& d : dirs) {
        Tap t[kMaxTaps];
        const int n = model->taps(d, t);
        REQUIRE(n >= 1);
        REQUIRE(n <= kMaxTaps);
        double sum = 0;
        for (int k = 0; k < n; ++k) {
          REQUIRE(t[k].weight >= 0);
          REQUIRE(t[k].index < model->support_count());
          sum += t[k].weight;
        }
        REQUIRE(sum == Approx(1.0).margin(1e-12));
      }
    }
  }
}

TEST_CASE("every grid model: direction -> cell -> direction round trips", "[grid]") {
  for (const auto& v : all_grid_variants()) {
    auto model = make_grid(v, 3000);
    REQUIRE(model);
    INFO(model->spec() << " on the " << to_string(v.domain));
    const size_t m = model->support_count();
    // A support's own direction interpolates mostly that support.
    size_t own = 0;
    for (size_t i = 0; i < m; ++i) {
      const Vec3 d = model->support_direction(i);
      REQUIRE(std::abs(length(d) - 1) < 1e-12);
      Tap t[kMaxTaps];
      const int n = model->taps(d, t);
      int best = 0;
      for (int k = 1; k < n; ++k) best = t[k].weight > t[best].weight ? k : best;
      own += t[best].index == i ? 1 : 0;
    }
    // square=none stores the disc's unused corners, which no direction reaches (survey: 21.5%).
    if (v.spec.find("square=none") != std::string::npos) CHECK(own >= m * 3 / 4);
    else CHECK(own == m);
    // A direction's cell (its largest tap) lies near it.
    std::mt19937_64 rng(2);
    const double cell = std::sqrt(domain_solid_angle(v.domain) / static_cast<double>(m));
    for (int k = 0; k < 500; ++k) {
      Vec3 d = random_direction(rng);
      if (!in_domain(v.domain, d)) d.z = -d.z;
      Tap t[kMaxTaps];
      const int n = model->taps(d, t);
      int best = 0;
      for (int j = 1; j < n; ++j) best = t[j].weight > t[best].weight ? j : best;
      CHECK(angle_between(d, model->support_direction(t[best].index)) < 6 * cell);
    }
  }
}

// cell() drives the area fit; the models' fast overrides must agree with the definition (the
// support of the largest tap, the first of equal ones) everywhere, including the pixel centres
// of the usual inputs and the directions exactly on seams.
TEST_CASE("every grid model: cell is the support of the largest tap", "[grid]") {
  std::mt19937_64 rng(3);
  const auto dirs = directions_with_pixel_centres(rng);
  for (const auto& v : all_grid_variants()) {
    for (size_t budget : {300u, 4096u}) {
      auto model = make_grid(v, budget);
      if (!model) continue;
      INFO(model->spec() << " on the " << to_string(v.domain));
      size_t mismatches = 0;
      for (Vec3 d : dirs) {
        if (!in_domain(v.domain, d)) d.z = -d.z;
        Tap t[kMaxTaps];
        const int n = model->taps(d, t);
        int best = 0;
        for (int k = 1; k < n; ++k) best = t[k].weight > t[best].weight ? k : best;
        if (model->cell(d) != t[best].index) {
          if (mismatches++ < 3) UNSCOPED_INFO("d = (" << d.x << ", " << d.y << ", " << d.z << ")");
        }
      }
      CHECK(mismatches == 0);
    }
  }
}

// The local form (GridModel::local_point, local_taps) is what the least-squares fit's block
// sums rely on: it must give taps() exactly, with the patch's indices, and weights that are
// bilinear in (fx, fy) by one formula, also beyond the patch (a block's samples can leave its
// patch by the bulge of its edges).
TEST_CASE("every grid model: the local form gives the taps, bilinear in each patch", "[grid]") {
  std::mt19937_64 rng(4);
  const auto dirs = directions_with_pixel_centres(rng);
  std::uniform_real_distribution<double> local(-0.25, 1.25);
  for (const auto& v : all_grid_variants()) {
    for (size_t budget : {300u, 4096u}) {
      auto model = make_grid(v, budget);
      if (!model) continue;
      INFO(model->spec() << " on the " << to_string(v.domain));
      size_t with_local_form = 0, wrong_taps = 0, not_bilinear = 0;
      for (Vec3 d : dirs) {
        if (!in_domain(v.domain, d)) d.z = -d.z;
        LocalPoint p;
        if (!model->local_point(d, &p)) continue;
        ++with_local_form;
        Tap exact[kMaxTaps], t[kMaxTaps];
        const int n = model->taps(d, exact);
        bool same = model->local_taps(p, t) == n;
        for (int k = 0; same && k < n; ++k) {
          same = t[k].index == exact[k].index && std::abs(t[k].weight - exact[k].weight) < 1e-12;
        }
        wrong_taps += same ? 0 : 1;
        Tap corner[4][kMaxTaps];
        bool bilinear = true;
        for (int c = 0; c < 4; ++c) {
          const LocalPoint unit_corner{p.patch, static_cast<double>(c & 1), static_cast<double>(c >> 1)};
          bilinear = bilinear && model->local_taps(unit_corner, corner[c]) == n;
        }
        for (int trial = 0; bilinear && trial < 4; ++trial) {
          const LocalPoint q{p.patch, local(rng), local(rng)};
          const double phi[4] = {(1 - q.fx) * (1 - q.fy), q.fx * (1 - q.fy), (1 - q.fx) * q.fy, q.fx * q.fy};
          bilinear = model->local_taps(q, t) == n;
          for (int k = 0; bilinear && k < n; ++k) {
            double w = 0;
            for (int c = 0; c < 4; ++c) {
              bilinear = bilinear && corner[c][k].index == exact[k].index;
              w += phi[c] * corner[c][k].weight;
            }
            bilinear = bilinear && t[k].index == exact[k].index && std::abs(t[k].weight - w) < 1e-12;
          }
        }
        not_bilinear += bilinear ? 0 : 1;
      }
      CHECK(wrong_taps == 0);
      CHECK(not_bilinear == 0);
      // Only the hemisphere pair's blend band around the equator (|z| < 1/n) has no local form.
      if (v.spec.rfind("hemi", 0) == 0 && v.domain == Domain::kSphere) CHECK(with_local_form * 10 >= dirs.size() * 7);
      else CHECK(with_local_form == dirs.size());
    }
  }
}

// The area fit's block walk (grid/cell_walk.h) gives whole input blocks to one cell when their
// corners and centre agree (and, for cells that are not convex, their border). Measured here
// against cell() per sample on a cube and an equirect input, at budgets where the walk is
// tiled; and the fit's values against the per-sample definition: each support the
// solid-angle-weighted mean of the samples in its cell.
TEST_CASE("every grid model: the tiled cell walk agrees with cell per sample", "[grid]") {
  auto wave = [](const Vec3& d, float* out) { out[0] = static_cast<float>(0.5 + 0.3 * d.x * d.y - 0.2 * d.z); };
  grid_test::for_each_model_on_tiled_inputs(wave, [](GridModel& model, const Target& target) {
    const CellWalk walk(target, model);
    INFO(model.spec() << " on a " << target.image().width() << " x " << target.image().height() << " input");
    REQUIRE(walk.tiled());
    const size_t m = model.support_count();
    std::vector<size_t> visits(target.size(), 0);
    size_t different = 0;
    walk.walk(0, walk.unit_count(), [&](uint32_t cell, size_t first, size_t n) {
      for (size_t s = first; s < first + n; ++s) {
        ++visits[s];
        different += cell != model.cell(target.direction(s));
      }
    });
    CHECK(std::count(visits.begin(), visits.end(), size_t{1}) == static_cast<std::ptrdiff_t>(target.size()));
    UNSCOPED_INFO(different << " of " << target.size() << " samples differ");
    // Measured: 0 on every model (before the pole cells' borders were checked, 8-32 samples of
    // the polar grids' pole cells went to the first row).
    CHECK(different == 0);

    std::vector<double> sum(m, 0.0), weight(m, 0.0);
    for (size_t s = 0; s < target.size(); ++s) {
      const uint32_t cell = model.cell(target.direction(s));
      sum[cell] += target.solid_angle(s) * target.value(s)[0];
      weight[cell] += target.solid_angle(s);
    }
    REQUIRE(model.fit(target, {}, nullptr).ok());
    size_t wrong = 0;
    for (size_t i = 0; i < m; ++i) {
      float expected;
      if (weight[i] > 0) expected = static_cast<float>(sum[i] / weight[i]);
      else target.lookup(model.support_direction(i), &expected);
      // The walk sums a cell's samples in another order: the same up to rounding.
      wrong += std::abs(model.values()[i] - expected) > 1e-6f * (1 + std::abs(expected));
    }
    CHECK(wrong == 0);
  });
}

TEST_CASE("every grid model: reconstruction is continuous across every seam", "[grid]") {
  // Random support values; walk great circles through the poles, the equator (octahedral fold,
  // hemisphere pair), phi = 0 (polar wrap), cube/HEALPix/Isocube face borders and the
  // |z| = 2/3 zone boundary in steps of 2e-5 rad: a seam would show as a jump of the order of
  // the values (0.1 .. 1), a continuous bilinear map moves by at most slope * step.
  const std::vector<std::pair<Vec3, Vec3>> circles = {
      {{1, 0, 0}, {0, 1, 0}},                      // equator
      {{1, 0, 0}, {0, 0, 1}},                      // meridian phi = 0 and pi
      {normalize(Vec3(1, 1, 0)), {0, 0, 1}},       // meridian phi = pi/4: cube edges, HEALPix corners
      {normalize(Vec3(1, 0.3, 0)), {0, 0, 1}},     // a generic meridian
      {normalize(Vec3(1, 2, 3)), normalize(Vec3(-2, 1, 0))},  // tilted circles
      {normalize(Vec3(0.3, -1, 0.2)), normalize(Vec3(1, 0.3, 0.1))},
  };
  for (const auto& v : all_grid_variants()) {
    auto model = make_grid(v, 1500);
    REQUIRE(model);
    INFO(model->spec() << " on the " << to_string(v.domain));
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<float> uni(0, 1);
    auto& values = model->values();
    values.resize(model->support_count());
    for (float& x : values) x = uni(rng);
    const double step = 2e-5;
    double worst = 0;
    for (auto [a, b] : circles) {
      b = normalize(b - a * dot(a, b));
      float previous;
      model->eval(a, &previous);
      for (double angle = step; angle <= kTwoPi + step / 2; angle += step) {
        const Vec3 d = a * std::cos(angle) + b * std::sin(angle);
        float value;
        model->eval(d, &value);
        // Below the horizon a hemisphere map is only clamped, not defined: skip those steps.
        if (in_domain(v.domain, d) && in_domain(v.domain, a * std::cos(angle - step) + b * std::sin(angle - step)))
          worst = std::max(worst, static_cast<double>(std::abs(value - previous)));
        previous = value;
      }
    }
    CHECK(worst < 0.01);
  }
}

TEST_CASE("every grid model: a constant is reproduced exactly and a linear function nearly", "[grid]") {
  const SphericalImage constant = grid_test::cube_image(24, 3, [](const Vec3&, float* o) {
    o[0] = 0.7f;
    o[1] = -2.5f;
    o[2] = 0.0f;
  });
  const SphericalImage linear = grid_test::cube_image(24, 1, [](const Vec3& d, float* o) {
    o[0] = static_cast<float>(0.5 + 0.3 * d.x - 0.2 * d.y + 0.25 * d.z);
  });
  std::mt19937_64 rng(4);
  for (const auto& v : all_grid_variants()) {
    const Target constant_target(constant, v.domain), linear_target(linear, v.domain);
    for (const char* fit : {"area", "lsq"}) {
      const grid_test::Variant spec{v.spec + (v.spec.find(':') == std::string::npos ? ":" : ",") + "fit=" + fit, v.domain};
      INFO(spec.spec << " on the " << to_string(v.domain));
      auto model = make_grid(spec, 3000, 3);
      REQUIRE(model);
      REQUIRE(model->fit(constant_target, {}, nullptr).ok());
      for (int k = 0; k < 200; ++k) {
        float out[3];
        model->eval(random_direction(rng), out);
        REQUIRE(out[0] == Approx(0.7f).margin(1e-5));
        REQUIRE(out[1] == Approx(-2.5f).margin(1e-5));
        REQUIRE(out[2] == Approx(0.0f).margin(1e-5));
      }
      auto lin = make_grid(spec, 3000, 1);
      REQUIRE(lin->fit(linear_target, {}, nullptr).ok());
      double squared = 0;
      for (size_t s = 0; s < linear_target.size(); ++s) {
        float out;
        lin->eval(linear_target.direction(s), &out);
        squared += std::pow(out - linear_target.value(s)[0], 2);
      }
      // The function spans about 0.8; a grid of ~250-750 supports resolves it to a few percent.
      CHECK(std::sqrt(squared / linear_target.size()) < 0.03);
    }
  }
}

TEST_CASE("every grid model: blob within budget, decode round trip, domains", "[grid]") {
  const SphericalImage image = grid_test::cube_image(16, 3, [](const Vec3& d, float* o) {
    o[0] = static_cast<float>(d.x * d.x);
    o[1] = static_cast<float>(std::max(0.0, d.z));
    o[2] = static_cast<float>(1 + d.y);
  });
  std::mt19937_64 rng(5);
  for (const auto& v : all_grid_variants()) {
    const Target target(image, v.domain);
    for (size_t budget : {200u, 333u, 1000u, 1024u, 2500u, 4096u, 7777u, 16384u}) {
      for (Precision precision : {Precision::kF32, Precision::kF16}) {
        auto model = make_grid(v, budget, 3, precision);
        if (!model) continue;
        INFO(model->spec() << " on the " << to_string(v.domain) << ", budget " << budget);
        REQUIRE(model->fit(target, {}, nullptr).ok());
        const auto blob = encode_blob(*model);
        REQUIRE(blob.size() <= budget);
        // The largest configuration within the budget: the next size up would not fit.
        auto decoded = decode_blob(blob);
        REQUIRE(decoded.ok());
        REQUIRE(decoded->model->spec().substr(0, decoded->model->spec().find(",fit")) ==
                model->spec().substr(0, model->spec().find(",fit")));
        REQUIRE(encode_blob(*decoded->model) == blob);
        for (int k = 0; k < 50; ++k) {
          const Vec3 d = random_direction(rng);
          float a[3], b[3];
          model->eval(d, a);
          decoded->model->eval(d, b);
          for (int c = 0; c < 3; ++c) {
            if (precision == Precision::kF32) REQUIRE(a[c] == b[c]);
            else REQUIRE(a[c] == Approx(b[c]).margin(2e-3));
          }
        }
      }
    }
  }
  // Families refuse the domains the survey does not allow, by name.
  for (const auto& family : Registry::instance().families()) {
    for (Domain domain : {Domain::kSphere, Domain::kHemisphere}) {
      if (std::find(family.domains.begin(), family.domains.end(), domain) != family.domains.end()) continue;
      ModelContext context;
      context.domain = domain;
      context.budget = 4096;
      auto refused = Registry::instance().create(family.name, context);
      REQUIRE_FALSE(refused.ok());
      CHECK(refused.status().message().find(std::string(to_string(domain))) != std::string::npos);
    }
  }
}

TEST_CASE("every grid model: describe reports the area deviation", "[grid]") {
  for (const auto& v : all_grid_variants()) {
    auto model = make_grid(v, 2000);
    REQUIRE(model);
    INFO(model->spec());
    const auto j = model->describe();
    REQUIRE(j.contains("area_deviation"));
    const double lo = j["area_deviation"][0], hi = j["area_deviation"][1];
    CHECK(lo >= 0);
    CHECK(lo <= 1 + 1e-6);
    CHECK(hi >= 1 - 1e-6);
  }
}

}  // namespace sphc
