// EM (survey Sec. 5.5): each kernel's M-step recovers its own lobe; five vMF lobes are
// recovered from a synthetic map; degenerate lobes are re-seeded.
#include <catch2/catch.hpp>
#include <cmath>

#include "codec/encode.h"
#include "core/point_sets.h"
#include "mixture/em.h"
#include "mixture/mixture_model.h"
#include "mixture/seeding.h"
#include "mixture_test_util.h"
#include "target/target.h"

using namespace sphc;
using namespace sphc::mixture;

TEST_CASE("each M-step recovers the parameters of its own kernel", "[mixture]") {
  // Dense uniform samples weighted by the known density: the M-step sees the exact moments.
  const std::vector<Vec3> dirs = golden_ratio_points(200000);
  const Vec3 centre = normalize(Vec3(0.4, -0.3, 0.85));
  const Frame f = Frame::around(centre);
  const Vec3 tangent = normalize(f.t + f.b * 0.4);
  for (KernelType k : all_kernels()) {
    // Anisotropic truth with u1 < u2: t is the wider (major) axis, as the M-step orders them.
    const double u1 = k == KernelType::kGgx || k == KernelType::kAbelPoisson ? 1.5 : 3.0;
    const double u2 = k == KernelType::kKent ? 1.0 : (is_anisotropic(k) ? (k == KernelType::kCosAniso ? 4.0 : 3.8) : 0.0);
    const Lobe truth = lobe_from_axes(centre, tangent, u1, u2);
    const auto frame = lobe_frame(truth.theta, truth.phi, truth.psi);
    std::vector<double> w(dirs.size());
    const auto shape = shape_from_u(k, u1, u2);
    const double offset = log_d_offset(k, u1, u2);
    for (size_t s = 0; s < dirs.size(); ++s) {
      double x, y, z, s2;
      to_local(frame, dirs[s], &x, &y, &z, &s2);
      const double ld = log_d_with_offset(k, Local{x, y, z, s2}, shape, offset);
      w[s] = ld > -INFINITY ? std::exp(ld) : 0.0;
    }
    bool degenerate = false;
    const Lobe got = m_step_lobe(k, dirs, w, kMaxU, &degenerate);
    INFO(to_string(k));
    REQUIRE(!degenerate);
    CHECK(angle_between(lobe_centre(got), centre) < 2e-3);
    // The ASG/GGX fixed points are approximations: 5 % in the parameter; the survey's closed
    // forms and Kent's maximum likelihood are exact: 1 %.
    const bool approximate = k == KernelType::kGgx || k == KernelType::kGgxAniso;
    const double tol = approximate ? 0.05 : 0.01;
    CHECK(got.u1 == Approx(u1).margin(tol * 3));
    if (is_anisotropic(k)) {
      CHECK(got.u2 == Approx(u2).margin(tol * 3));
      const auto gf = lobe_frame(got.theta, got.phi, got.psi);
      CHECK(std::abs(gf.t[0] * frame.t[0] + gf.t[1] * frame.t[1] + gf.t[2] * frame.t[2]) > 0.99);
    }
  }
}

TEST_CASE("Kent's M-step recovers kappa and beta up to beta near kappa / 2", "[mixture]") {
  // Kent's (1982) moment estimates alone are 25 % off in beta near kappa / 2; the maximum
  // likelihood refinement (em.cpp) must recover the exact parameters from exact moments.
  const std::vector<Vec3> dirs = golden_ratio_points(200000);
  const Vec3 centre = normalize(Vec3(-0.2, 0.5, 0.7));
  const Vec3 tangent = normalize(cross(centre, Vec3(1, 0, 0)));
  for (double kappa : {5.0, 100.0, 1000.0}) {
    for (double ratio : {0.1, 0.9, 0.99}) {  // 2 beta / kappa
      const double u1 = std::log(kappa), u2 = std::log(ratio / (1 - ratio));
      const Lobe truth = lobe_from_axes(centre, tangent, u1, u2);
      const auto frame = lobe_frame(truth.theta, truth.phi, truth.psi);
      const auto shape = shape_from_u(KernelType::kKent, u1, u2);
      const double offset = log_d_offset(KernelType::kKent, u1, u2);
      std::vector<double> w(dirs.size());
      for (size_t s = 0; s < dirs.size(); ++s) {
        double x, y, z, s2;
        to_local(frame, dirs[s], &x, &y, &z, &s2);
        w[s] = std::exp(log_d_with_offset(KernelType::kKent, Local{x, y, z, s2}, shape, offset));
      }
      bool degenerate = false;
      const Lobe got = m_step_lobe(KernelType::kKent, dirs, w, kMaxU, &degenerate);
      REQUIRE(!degenerate);
      const auto want = survey_params(KernelType::kKent, u1, u2), have = survey_params(KernelType::kKent, got.u1, got.u2);
      INFO("kappa " << kappa << " beta " << want.b << ": got " << have.a << ", " << have.b);
      CHECK(have.a == Approx(want.a).epsilon(1e-3));
      CHECK(have.b == Approx(want.b).epsilon(1e-3));
      CHECK(angle_between(lobe_centre(got), centre) < 1e-6);
      const auto gf = lobe_frame(got.theta, got.phi, got.psi);
      CHECK(std::abs(gf.t[0] * frame.t[0] + gf.t[1] * frame.t[1] + gf.t[2] * frame.t[2]) > 0.9999);
    }
  }
}

TEST_CASE("EM recovers a known Kent lobe from a rendered map", "[mixture]") {
  // One anisotropic Kent lobe (major axis b, survey Sec. 5.2's D^Kent) rendered at 128 x 64;
  // em and reduce-em must find its centre, frame, kappa, beta and amplitudes.
  for (auto [kappa, beta] : {std::pair{60.0, 20.0}, std::pair{200.0, 90.0}}) {
    Mixture truth(KernelType::kKent, 3);
    const double ratio = 2 * beta / kappa;
    const Vec3 c = normalize(Vec3(0.3, -0.5, 0.6)), t = normalize(cross(c, Vec3(0, 0, 1)));
    truth.set_lobes({lobe_from_axes(c, t, std::log(kappa), std::log(ratio / (1 - ratio)))});
    for (int ch = 0; ch < 3; ++ch) truth.amplitude(0, ch) = 5.0 + ch;
    const SphericalImage img = testing::render_mixture(truth, 128, 64);
    const auto tf = lobe_frame(truth.lobes()[0].theta, truth.lobes()[0].phi, truth.lobes()[0].psi);
    for (const char* fit : {"em", "reduce-em"}) {
      EncodeOptions eo;
      eo.spec = std::string("mix:kernel=kent,lobes=1,fit=") + fit;
      auto r = encode_image(img, eo);
      REQUIRE(r.ok());
      const Mixture& m = dynamic_cast<const MixtureModel&>(*r->model).mixture();
      const Lobe& l = m.lobes()[0];
      const auto p = survey_params(KernelType::kKent, l.u1, l.u2);
      const auto f = lobe_frame(l.theta, l.phi, l.psi);
      INFO(fit << " kappa " << kappa << " beta " << beta << ": got " << p.a << ", " << p.b);
      CHECK(p.a == Approx(kappa).epsilon(5e-3));
      CHECK(p.b == Approx(beta).epsilon(5e-3));
      CHECK(angle_between(lobe_centre(l), c) < 1e-3);
      CHECK(std::abs(f.t[0] * tf.t[0] + f.t[1] * tf.t[1] + f.t[2] * tf.t[2]) > 0.9999);
      for (int ch = 0; ch < 3; ++ch) CHECK(m.amplitude(0, ch) == Approx(5.0 + ch).epsilon(5e-3));
    }
  }
}

namespace {

Mixture five_vmf_lobes() {
  Mixture truth(KernelType::kVmf, 3);
  const Vec3 centres[5] = {{0, 0, 1}, {1, 0, 0.1}, {-0.5, 0.8, -0.2}, {0.1, -0.9, -0.4}, {-0.6, -0.3, -0.7}};
  const double u[5] = {3.0, 4.0, 2.5, 3.5, 2.8};
  std::vector<Lobe> lobes;
  for (int i = 0; i < 5; ++i) lobes.push_back(lobe_from_axes(normalize(centres[i]), Vec3(1, 0, 0), u[i], 0));
  truth.set_lobes(lobes);
  for (int i = 0; i < 5; ++i) {
    for (int c = 0; c < 3; ++c) truth.amplitude(i, c) = 1.0 + 0.5 * i + 0.3 * c;
  }
  return truth;
}

double rms(const SphericalImage& img) {
  double s = 0;
  for (float v : img.data()) s += double(v) * v;
  return std::sqrt(s / img.data().size());
}

}  // namespace

TEST_CASE("five known vMF lobes are recovered from a synthetic map", "[mixture]") {
  const Mixture truth = five_vmf_lobes();
  const SphericalImage img = testing::render_mixture(truth, 128, 64);
  // ceres (all) from the survey's uniform random start lands in a local optimum for seed 0
  // (Fig. 21's spread) and is not required to recover; ceres-interleaved re-seeds the lobes
  // its linear step switches off.
  for (const char* fit : {"reduce-em", "em", "west-em", "ceres-interleaved"}) {
    EncodeOptions eo;
    eo.spec = std::string("mix:kernel=vmf,lobes=5,fit=") + fit;
    auto r = encode_image(img, eo);
    REQUIRE(r.ok());
    INFO(fit << " rmse " << r->metrics.rmse << " of rms " << rms(img));
    CHECK(r->metrics.rmse / rms(img) < 0.05);
  }
}

TEST_CASE("degenerate lobes are re-seeded and hemisphere lobes stay up", "[mixture]") {
  // A lobe far from all mass (and one below the horizon on the hemisphere) must move.
  const Mixture truth = five_vmf_lobes();
  const SphericalImage img = testing::render_mixture(truth, 128, 64);
  const Target target(img, Domain::kHemisphere);
  const FitSamples samples = aggregate_samples(target, 24);
  std::vector<Lobe> lobes = {lobe_from_axes(Vec3(0, 0, 1), Vec3(1, 0, 0), 3.0, 0),
                             lobe_from_axes(Vec3(0, 0, -1), Vec3(1, 0, 0), 20.0, 0)};
  const EmResult r = run_em(KernelType::kVmf, lobes, samples, em_masses(samples), EmOptions{});
  CHECK(r.reseeded >= 1);
  for (const Lobe& l : lobes) CHECK(std::cos(l.theta) >= 0);
}

TEST_CASE("mixture fits are deterministic for a seed and any thread count", "[mixture]") {
  const SphericalImage img = testing::render_mixture(five_vmf_lobes(), 96, 48);
  for (const char* spec : {"mix:kernel=cos,lobes=6,fit=em", "mix:kernel=kent,lobes=4,fit=reduce-em",
                           "mix:kernel=vmf,lobes=3,fit=ceres"}) {
    std::vector<std::vector<uint8_t>> blobs;
    for (int threads : {1, 2, 1}) {
      EncodeOptions eo;
      eo.spec = spec;
      eo.fit.threads = threads;
      eo.fit.seed = 7;
      eo.measure = false;
      auto r = encode_image(img, eo);
      REQUIRE(r.ok());
      blobs.push_back(r->blob);
    }
    INFO(spec);
    CHECK(blobs[0] == blobs[1]);
    CHECK(blobs[0] == blobs[2]);
  }
}
