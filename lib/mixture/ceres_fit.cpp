#include "mixture/ceres_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "mixture/lsq.h"
#include "mixture/seeding.h"

namespace sphc::mixture {
namespace {

using Jet5 = ceres::Jet<double, 5>;

// Geometry block layout: isotropic (theta, phi, u1), anisotropic (theta, phi, psi, u1, u2).
int geometry_size(KernelType k) { return is_anisotropic(k) ? 5 : 3; }

void lobe_to_block(KernelType k, const Lobe& l, double* g) {
  g[0] = l.theta, g[1] = l.phi;
  if (is_anisotropic(k)) g[2] = l.psi, g[3] = l.u1, g[4] = l.u2;
  else g[2] = l.u1;
}

Lobe block_to_lobe(KernelType k, const double* g) {
  Lobe l;
  l.theta = g[0], l.phi = g[1];
  if (is_anisotropic(k)) l.psi = g[2], l.u1 = g[3], l.u2 = g[4];
  else l.u1 = g[2];
  return l;
}

// G and its derivatives with respect to the geometry block (up to 5 entries).
double kernel_with_gradient(KernelType k, const double* g, const Vec3& d, double* grad) {
  const bool aniso = is_anisotropic(k);
  Jet5 theta(g[0], 0), phi(g[1], 1);
  Jet5 psi = aniso ? Jet5(g[2], 2) : Jet5(0.0);
  Jet5 u1 = aniso ? Jet5(g[3], 3) : Jet5(g[2], 2);
  Jet5 u2 = aniso ? Jet5(g[4], 4) : Jet5(0.0);
  const FrameT<Jet5> f = lobe_frame(theta, phi, psi);
  Jet5 x, y, z, s2;
  to_local(f, d, &x, &y, &z, &s2);
  const Jet5 v = eval_g(k, x, y, z, s2, shape_from_u(k, u1, u2));
  const int size = geometry_size(k);
  for (int i = 0; i < size; ++i) grad[i] = std::isfinite(v.v[i]) ? v.v[i] : 0.0;
  return v.a;
}

class ChunkCost final : public ceres::CostFunction {
 public:
  ChunkCost(KernelType kernel, int lobes, const FitSamples& samples, size_t begin, size_t end)
      : kernel_(kernel), lobes_(lobes), samples_(samples), begin_(begin), end_(end) {
    const int ch = samples.channels;
    set_num_residuals(static_cast<int>((end - begin) * ch));
    for (int i = 0; i < lobes; ++i) mutable_parameter_block_sizes()->push_back(geometry_size(kernel));
    for (int i = 0; i < lobes; ++i) mutable_parameter_block_sizes()->push_back(ch);
    mutable_parameter_block_sizes()->push_back(ch);
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const int ch = samples_.channels, gs = geometry_size(kernel_);
    const double* offset = params[2 * lobes_];
    double grad[5];
    for (size_t s = begin_; s < end_; ++s) {
      const size_t row0 = (s - begin_) * ch;
      const double sw = std::sqrt(samples_.pixels[s]);
      const double* f = samples_.value(s);
      for (int c = 0; c < ch; ++c) residuals[row0 + c] = sw * (offset[c] - f[c]);
      for (int i = 0; i < lobes_; ++i) {
        const double* a = params[lobes_ + i];
        const double gval = kernel_with_gradient(kernel_, params[i], samples_.directions[s], grad);
        for (int c = 0; c < ch; ++c) residuals[row0 + c] += sw * a[c] * gval;
        if (jacobians == nullptr) continue;
        if (jacobians[i] != nullptr) {
          for (int c = 0; c < ch; ++c) {
            for (int k = 0; k < gs; ++k) jacobians[i][(row0 + c) * gs + k] = sw * a[c] * grad[k];
          }
        }
        if (jacobians[lobes_ + i] != nullptr) {
          for (int c = 0; c < ch; ++c) {
            for (int k = 0; k < ch; ++k) jacobians[lobes_ + i][(row0 + c) * ch + k] = c == k ? sw * gval : 0.0;
          }
        }
      }
      if (jacobians != nullptr && jacobians[2 * lobes_] != nullptr) {
        for (int c = 0; c < ch; ++c) {
          for (int k = 0; k < ch; ++k) jacobians[2 * lobes_][(row0 + c) * ch + k] = c == k ? sw : 0.0;
        }
      }
    }
    for (int r = 0; r < num_residuals(); ++r) {
      if (!std::isfinite(residuals[r])) return false;
    }
    return true;
  }

 private:
  KernelType kernel_;
  int lobes_;
  const FitSamples& samples_;
  size_t begin_, end_;
};

constexpr size_t kChunk = 64;

// A lobe is dead when its luminance amplitude is not positive or below 1e-3 of the largest:
// geometry-only rounds cannot revive it (its residual gradient vanishes with the amplitude).
// Dead lobes move to the samples of largest positive luminance residual, at least four
// sample spacings apart, with a width of four spacings. Returns the number moved.
int reseed_dead_lobes(Mixture& m, const FitSamples& samples, double max_u1, int limit) {
  const int n = static_cast<int>(m.size()), ch = m.channels();
  std::vector<double> lum(n);
  double largest = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<double> a(ch);
    for (int c = 0; c < ch; ++c) a[c] = m.amplitude(i, c);
    lum[i] = luminance(a.data(), ch);
    largest = std::max(largest, lum[i]);
  }
  std::vector<int> dead;
  for (int i = 0; i < n && static_cast<int>(dead.size()) < limit; ++i) {
    if (!(lum[i] > 1e-3 * largest)) dead.push_back(i);
  }
  if (dead.empty() || !(largest > 0)) return 0;
  std::vector<double> residual(samples.size()), v(ch);
  for (size_t s = 0; s < samples.size(); ++s) {
    m.eval(samples.directions[s], v.data());
    residual[s] = luminance(samples.value(s), ch) - luminance(v.data(), ch);
  }
  const double spacing = samples.spacing(), min_cos = std::cos(4 * spacing);
  const double spread = 16 * spacing * spacing;
  std::vector<Lobe> lobes = m.lobes();
  std::vector<Vec3> placed;
  int moved = 0;
  for (int i : dead) {
    size_t best = samples.size();
    for (size_t s = 0; s < samples.size(); ++s) {
      if (!(residual[s] > 0) || (best < samples.size() && residual[s] <= residual[best])) continue;
      bool near = false;
      for (const Vec3& p : placed) near = near || dot(p, samples.directions[s]) > min_cos;
      if (!near) best = s;
    }
    if (best == samples.size()) break;
    const Vec3 c = samples.directions[best];
    placed.push_back(c);
    const Frame f = Frame::around(c);
    lobes[i] = lobe_from_spread(m.kernel(), c, f.t, spread, spread, 1 - spread, max_u1);
    ++moved;
  }
  const std::vector<double> amplitudes = m.amplitudes(), offset = m.offset();
  m.set_lobes(std::move(lobes));
  m.amplitudes() = amplitudes;
  m.offset() = offset;
  return moved;
}

struct Blocks {
  std::vector<std::vector<double>> geometry, amplitude;
  std::vector<double> offset;
  std::vector<double*> pointers() {
    std::vector<double*> p;
    for (auto& g : geometry) p.push_back(g.data());
    for (auto& a : amplitude) p.push_back(a.data());
    p.push_back(offset.data());
    return p;
  }
};

Blocks blocks_from(const Mixture& m) {
  Blocks b;
  const int gs = geometry_size(m.kernel()), ch = m.channels();
  for (size_t i = 0; i < m.size(); ++i) {
    b.geometry.emplace_back(gs);
    lobe_to_block(m.kernel(), m.lobes()[i], b.geometry.back().data());
    b.amplitude.emplace_back(ch);
    for (int c = 0; c < ch; ++c) b.amplitude.back()[c] = m.amplitude(i, c);
  }
  b.offset = m.offset();
  return b;
}

void blocks_to(const Blocks& b, Mixture& m) {
  std::vector<Lobe> lobes;
  for (const auto& g : b.geometry) lobes.push_back(block_to_lobe(m.kernel(), g.data()));
  m.set_lobes(std::move(lobes));
  for (size_t i = 0; i < m.size(); ++i) {
    for (int c = 0; c < m.channels(); ++c) m.amplitude(i, c) = b.amplitude[i][c];
  }
  m.offset() = b.offset;
}

}  // namespace

Status fit_ceres(Mixture& mixture, const FitSamples& samples, const CeresFitOptions& options, FitSummary* summary) {
  const KernelType k = mixture.kernel();
  const int n = static_cast<int>(mixture.size());
  if (n == 0 || samples.size() == 0) return Status::Ok();
  const LsqOptions lsq{options.nonneg, true, options.threads};
  SPHC_RETURN_IF_ERROR(fit_amplitudes(mixture, samples, lsq));
  const double max_u1 = max_sharpness(k, samples.spacing());
  const bool aniso = is_anisotropic(k);
  const double theta_max = samples.domain == Domain::kHemisphere ? 0.5 * kPi : kPi;

  auto solve = [&](bool geometry_only, int iterations, ceres::Solver::Summary* out) {
    Blocks blocks = blocks_from(mixture);
    ceres::Problem::Options popt;
    popt.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(popt);
    std::vector<double*> ptrs = blocks.pointers();
    for (size_t b = 0; b < samples.size(); b += kChunk) {
      problem.AddResidualBlock(new ChunkCost(k, n, samples, b, std::min(samples.size(), b + kChunk)), nullptr, ptrs);
    }
    for (int i = 0; i < n; ++i) {
      double* g = ptrs[i];
      problem.SetParameterLowerBound(g, 0, 0.0);
      problem.SetParameterUpperBound(g, 0, theta_max);
      const int u1 = aniso ? 3 : 2;
      problem.SetParameterLowerBound(g, u1, min_u(k));
      problem.SetParameterUpperBound(g, u1, std::max(min_u(k) + 1e-9, max_u1));
      if (aniso) {
        const bool kent = k == KernelType::kKent;
        problem.SetParameterLowerBound(g, 4, kent ? -20.0 : min_u(k));
        problem.SetParameterUpperBound(g, 4, kent ? 20.0 : std::max(min_u(k) + 1e-9, max_u1));
      }
      if (geometry_only) problem.SetParameterBlockConstant(ptrs[n + i]);
      else if (options.nonneg) {
        for (int c = 0; c < mixture.channels(); ++c) problem.SetParameterLowerBound(ptrs[n + i], c, 0.0);
      }
    }
    if (geometry_only) problem.SetParameterBlockConstant(ptrs[2 * n]);
    ceres::Solver::Options sopt;
    sopt.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    sopt.max_num_iterations = iterations;
    sopt.num_threads = 1;
    sopt.logging_type = ceres::SILENT;
    sopt.minimizer_progress_to_stdout = false;
    ceres::Solve(sopt, &problem, out);
    blocks_to(blocks, mixture);
  };

  ceres::Solver::Summary s;
  double initial = -1;
  int iterations = 0;
  if (!options.interleaved) {
    solve(false, options.max_iterations, &s);
    initial = s.initial_cost;
    iterations = static_cast<int>(s.iterations.size());
  } else {
    const int per_round = std::max(1, options.max_iterations / std::max(1, options.rounds));
    int reseeded = 0;
    for (int r = 0; r < options.rounds; ++r) {
      solve(true, per_round, &s);
      if (initial < 0) initial = s.initial_cost;
      iterations += static_cast<int>(s.iterations.size());
      SPHC_RETURN_IF_ERROR(fit_amplitudes(mixture, samples, lsq));
      // Between rounds (not after the last): lobes the linear step switched off are moved to
      // the largest residuals, as EM re-seeds its degenerate components.
      if (r + 1 < options.rounds && reseeded < 4 * n) {
        const int moved = reseed_dead_lobes(mixture, samples, max_u1, 4 * n - reseeded);
        if (moved > 0) {
          reseeded += moved;
          SPHC_RETURN_IF_ERROR(fit_amplitudes(mixture, samples, lsq));
        }
      }
      if (options.progress_fraction) options.progress_fraction((r + 1.0) / options.rounds);
    }
    if (summary != nullptr && reseeded > 0) summary->notes.push_back("re-seeded " + std::to_string(reseeded) + " dead lobes");
  }
  if (summary != nullptr) {
    summary->iterations += iterations;
    summary->initial_cost = initial;
    summary->final_cost = s.final_cost;
    summary->termination = ceres::TerminationTypeToString(s.termination_type);
  }
  return Status::Ok();
}

double ceres_jacobian_error(const Mixture& mixture, const FitSamples& samples, size_t count) {
  const int n = static_cast<int>(mixture.size());
  ChunkCost cost(mixture.kernel(), n, samples, 0, std::min(count, samples.size()));
  Blocks blocks = blocks_from(mixture);
  std::vector<double*> ptrs = blocks.pointers();
  const auto& sizes = cost.parameter_block_sizes();
  const int rows = cost.num_residuals();
  std::vector<std::vector<double>> jac(sizes.size());
  std::vector<double*> jp;
  for (size_t b = 0; b < sizes.size(); ++b) {
    jac[b].resize(static_cast<size_t>(rows) * sizes[b]);
    jp.push_back(jac[b].data());
  }
  std::vector<double> r0(rows), rp(rows), rm(rows);
  cost.Evaluate(ptrs.data(), r0.data(), jp.data());
  double worst = 0;
  for (size_t b = 0; b < sizes.size(); ++b) {
    for (int k = 0; k < sizes[b]; ++k) {
      const double saved = ptrs[b][k];
      const double h = 1e-6 * std::max(1.0, std::abs(saved));
      ptrs[b][k] = saved + h;
      cost.Evaluate(ptrs.data(), rp.data(), nullptr);
      ptrs[b][k] = saved - h;
      cost.Evaluate(ptrs.data(), rm.data(), nullptr);
      ptrs[b][k] = saved;
      for (int r = 0; r < rows; ++r) {
        const double fd = (rp[r] - rm[r]) / (2 * h);
        const double an = jac[b][static_cast<size_t>(r) * sizes[b] + k];
        worst = std::max(worst, std::abs(fd - an) / std::max(1.0, std::abs(an)));
      }
    }
  }
  return worst;
}

}  // namespace sphc::mixture
