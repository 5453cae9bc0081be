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

struct Normal {
  Eigen::MatrixXd gram;  // upper triangle used
  Eigen::MatrixXd rhs;
};

}  // namespace

Status fit_amplitudes(Mixture& mixture, const FitSamples& samples, const LsqOptions& options) {
  const int n = static_cast<int>(mixture.size());
  const int ch = mixture.channels();
  const int m = n + (options.offset ? 1 : 0);
  if (m == 0) return Status::Ok();
  const size_t count = samples.size();
  // Few large chunks: each partial holds an m x m matrix.
  const size_t chunk = std::max<size_t>(4096, (count + 7) / 8);
  Normal init{Eigen::MatrixXd::Zero(m, m), Eigen::MatrixXd::Zero(m, ch)};
  Normal total = parallel_reduce(
      count, chunk, options.threads, init,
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
          if (options.offset) {
            idx.push_back(n);
            val.push_back(1.0);
          }
          const double* f = samples.value(s);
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
        return acc;
      });
  Eigen::MatrixXd gram = total.gram.selfadjointView<Eigen::Upper>();
  const double mean_diag = gram.diagonal().sum() / m;
  if (!(mean_diag > 0) || !std::isfinite(mean_diag)) {
    // No lobe sees any sample: amplitudes stay zero, the offset is the mean.
    mixture.amplitudes().assign(mixture.amplitudes().size(), 0.0);
    return Status::Ok();
  }
  gram.diagonal().array() += 1e-10 * mean_diag;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(gram);
  Eigen::MatrixXd x = ldlt.solve(total.rhs);
  if (!x.allFinite()) return Status::Numerical("mixture least squares: singular normal equations");
  if (options.nonneg) {
    for (int c = 0; c < ch; ++c) {
      Eigen::VectorXd v = x.col(c);
      for (int i = 0; i < n; ++i) v[i] = std::max(v[i], 0.0);
      // Cyclic coordinate descent on 1/2 x^T G x - r^T x with x_i >= 0 for lobes.
      Eigen::VectorXd grad = gram * v - total.rhs.col(c);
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
