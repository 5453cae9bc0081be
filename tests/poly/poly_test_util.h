// Helpers of the [poly] tests: Gram matrices of a basis under a product quadrature rule.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "poly/basis.h"
#include "poly/quadrature.h"

namespace sphc::test {

// values(i, k) = b_i(dirs[k]).
inline Eigen::MatrixXd basis_values(const Basis& basis, const std::vector<Vec3>& dirs) {
  const size_t n = basis.size();
  Eigen::MatrixXd v(n, dirs.size());
  std::vector<double> batch(n * Basis::kMaxBatch);
  for (size_t b = 0; b < dirs.size(); b += Basis::kMaxBatch) {
    const size_t count = std::min(Basis::kMaxBatch, dirs.size() - b);
    basis.eval(std::span<const Vec3>(dirs.data() + b, count), batch.data(), Basis::kMaxBatch);
    for (size_t i = 0; i < n; ++i) {
      for (size_t k = 0; k < count; ++k) v(i, b + k) = batch[i * Basis::kMaxBatch + k];
    }
  }
  return v;
}

// G = sum_k w_k weight(d_k) b(d_k) b(d_k)^T.
inline Eigen::MatrixXd gram(const Basis& basis, const SphereQuadrature& q,
                            const std::function<double(const Vec3&)>& weight = nullptr) {
  const Eigen::MatrixXd v = basis_values(basis, q.directions);
  Eigen::VectorXd w(q.weights.size());
  for (size_t k = 0; k < q.weights.size(); ++k) w[k] = q.weights[k] * (weight ? weight(q.directions[k]) : 1.0);
  return v * w.asDiagonal() * v.transpose();
}

inline double max_deviation_from_identity(const Eigen::MatrixXd& g) {
  return (g - Eigen::MatrixXd::Identity(g.rows(), g.cols())).cwiseAbs().maxCoeff();
}
inline double max_off_diagonal(const Eigen::MatrixXd& g) {
  Eigen::MatrixXd o = g;
  o.diagonal().setZero();
  return o.cwiseAbs().maxCoeff();
}

}  // namespace sphc::test
