#include "mixture/lsq.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace sphc::mixture {
namespace {

// Kernel values below this fraction of the peak are dropped from the normal equations: it
// makes the Gram matrix of compact lobes sparse (fast SRBF fits with hundreds of lobes) at a
// relative error far below f32 storage.
constexpr double kNegligibleKernel = 1e-12;

}  // namespace

AmplitudeSystem amplitude_system(const Mixture& mixture, const FitSamples& samples, bool offset, int threads) {
  const int n = static_cast<int>(mixture.size());
  const int ch = mixture.channels();
  const int m = n + (offset ? 1 : 0);
  const size_t count = samples.size();
  struct Normal {
    Eigen::MatrixXd gram;  // upper triangle accumulated
    Eigen::MatrixXd rhs;
    double value_energy = 0, weight = 0;
  };
  // Few large chunks: each partial holds an m x m matrix.
  const size_t chunk = std::max<size_t>(4096, (count + 7) / 8);
  Normal init{Eigen::MatrixXd::Zero(m, m), Eigen::MatrixXd::Zero(m, ch)};
  Normal total = parallel_reduce(
      count, chunk, threads, init,
      [&](size_t begin, size_t end) {
        Normal part{Eigen::MatrixXd::Zero(m, m), Eigen::MatrixXd::Zero(m, ch)};
        std::vector<double> g(n);
        std::vector<int> idx;
        std::vector<double> val;
        for (size_t s = begin; s < end; ++s) {
          const double w = samples.pixels[s];
          mixture.eval_kernels(samples.directions[s], g.data());
          idx.clear();
          val.clear();
          for (int i = 0; i < n; ++i) {
            if (g[i] > kNegligibleKernel) {
              idx.push_back(i);
              val.push_back(g[i]);
            }
          }
          if (offset) {
            idx.push_back(n);
            val.push_back(1.0);
          }
          const double* f = samples.value(s);
          for (int c = 0; c < ch; ++c) part.value_energy += w * f[c] * f[c];
          part.weight += w * ch;
          for (size_t a = 0; a < idx.size(); ++a) {
            const double wa = w * val[a];
            for (size_t b = a; b < idx.size(); ++b) part.gram(idx[a], idx[b]) += wa * val[b];
            for (int c = 0; c < ch; ++c) part.rhs(idx[a], c) += wa * f[c];
          }
        }
        return part;
      },
      [](Normal acc, Normal part) {
        acc.gram += part.gram;
        acc.rhs += part.rhs;
        acc.value_energy += part.value_energy;
        acc.weight += part.weight;
        return acc;
      });
  AmplitudeSystem system;
  system.gram = total.gram.selfadjointView<Eigen::Upper>();
  system.rhs = std::move(total.rhs);
  system.value_energy = total.value_energy;
  system.weight = total.weight;
  system.offset = offset;
  return system;
}

double AmplitudeSystem::squared_error(const Eigen::MatrixXd& x) const {
  return std::max(0.0, value_energy - 2 * (x.array() * rhs.array()).sum() + (x.transpose() * gram * x).trace());
}

double AmplitudeSystem::rmse(const Eigen::MatrixXd& x) const {
  return weight > 0 ? std::sqrt(squared_error(x) / weight) : 0.0;
}

AmplitudeSystem AmplitudeSystem::subset(const std::vector<int>& keep) const {
  std::vector<int> rows = keep;
  if (offset) rows.push_back(static_cast<int>(gram.rows()) - 1);
  const int m = static_cast<int>(rows.size());
  AmplitudeSystem s;
  s.gram.resize(m, m);
  s.rhs.resize(m, rhs.cols());
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) s.gram(a, b) = gram(rows[a], rows[b]);
    s.rhs.row(a) = rhs.row(rows[a]);
  }
  s.value_energy = value_energy;
  s.weight = weight;
  s.offset = offset;
  return s;
}

Result<Eigen::MatrixXd> solve_amplitudes(const AmplitudeSystem& system, bool nonneg) {
  const int m = static_cast<int>(system.gram.rows());
  const int ch = static_cast<int>(system.rhs.cols());
  const int n = m - (system.offset ? 1 : 0);
  if (m == 0) return Eigen::MatrixXd(0, ch);
  Eigen::MatrixXd gram = system.gram;
  const double mean_diag = gram.diagonal().sum() / m;
  if (!(mean_diag > 0) || !std::isfinite(mean_diag)) {
    // No lobe sees any sample: every amplitude is zero.
    return Eigen::MatrixXd(Eigen::MatrixXd::Zero(m, ch));
  }
  gram.diagonal().array() += 1e-10 * mean_diag;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(gram);
  Eigen::MatrixXd x = ldlt.solve(system.rhs);
  if (!x.allFinite()) return Status::Numerical("mixture least squares: singular normal equations");
  if (nonneg) {
    for (int c = 0; c < ch; ++c) {
      Eigen::VectorXd v = x.col(c);
      for (int i = 0; i < n; ++i) v[i] = std::max(v[i], 0.0);
      // Cyclic coordinate descent on 1/2 x^T G x - r^T x with x_i >= 0 for lobes.
      Eigen::VectorXd grad = gram * v - system.rhs.col(c);
      for (int sweep = 0; sweep < 500; ++sweep) {
        double change = 0, scale = 0;
        for (int i = 0; i < m; ++i) {
          const double old = v[i];
          double next = old - grad[i] / gram(i, i);
          if (i < n) next = std::max(next, 0.0);
          const double delta = next - old;
          if (delta != 0) {
            grad += gram.col(i) * delta;
            v[i] = next;
          }
          change = std::max(change, std::abs(delta));
          scale = std::max(scale, std::abs(next));
        }
        if (change <= 1e-12 * std::max(scale, 1e-300)) break;
      }
      x.col(c) = v;
    }
  }
  return x;
}

Status fit_amplitudes(Mixture& mixture, const FitSamples& samples, const LsqOptions& options) {
  const int n = static_cast<int>(mixture.size());
  const int ch = mixture.channels();
  if (n + (options.offset ? 1 : 0) == 0) return Status::Ok();
  const AmplitudeSystem system = amplitude_system(mixture, samples, options.offset, options.threads);
  auto solved = solve_amplitudes(system, options.nonneg);
  if (!solved.ok()) return solved.status();
  const Eigen::MatrixXd& x = solved.value();
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < ch; ++c) mixture.amplitude(i, c) = x(i, c);
  }
  for (int c = 0; c < ch; ++c) mixture.offset()[c] = options.offset ? x(n, c) : 0.0;
  return Status::Ok();
}

double sample_rmse(const Mixture& mixture, const FitSamples& samples, int threads) {
  const int ch = mixture.channels();
  struct Acc {
    double err = 0, weight = 0;
  };
  const Acc acc = parallel_reduce(
      samples.size(), 4096, threads, Acc{},
      [&](size_t begin, size_t end) {
        Acc a;
        std::vector<double> v(ch);
        for (size_t s = begin; s < end; ++s) {
          mixture.eval(samples.directions[s], v.data());
          const double* f = samples.value(s);
          for (int c = 0; c < ch; ++c) a.err += samples.pixels[s] * (v[c] - f[c]) * (v[c] - f[c]);
          a.weight += samples.pixels[s] * ch;
        }
        return a;
      },
      [](Acc x, Acc y) {
        x.err += y.err;
        x.weight += y.weight;
        return x;
      });
  return acc.weight > 0 ? std::sqrt(acc.err / acc.weight) : 0.0;
}

}  // namespace sphc::mixture
