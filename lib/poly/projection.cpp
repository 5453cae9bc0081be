#include "poly/projection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/parallel.h"

namespace sphc {
namespace {

constexpr size_t kBatch = Basis::kMaxBatch;
// Independent partial sums per coefficient: the compiler may vectorize element-wise updates
// (but never a reassociated reduction, we build without fast-math), so we give it lanes.
constexpr size_t kLanes = 8;
constexpr int kMaxChannels = 4;

// One batch of samples: directions padded to a multiple of kLanes with zero-weight samples.
struct SampleBatch {
  Vec3 dirs[kBatch];
  double weight[kBatch];
  double weighted_value[kMaxChannels][kBatch];
  size_t count = 0, padded = 0;

  void load(const Target& target, size_t begin, size_t end) {
    const int c = target.channels();
    count = end - begin;
    padded = (count + kLanes - 1) / kLanes * kLanes;
    for (size_t k = 0; k < count; ++k) {
      const size_t s = begin + k;
      dirs[k] = target.direction(s);
      weight[k] = target.solid_angle(s);
      const float* v = target.value(s);
      for (int ch = 0; ch < c; ++ch) weighted_value[ch][k] = weight[k] * static_cast<double>(v[ch]);
    }
    for (size_t k = count; k < padded; ++k) {
      dirs[k] = {0, 0, 1};
      weight[k] = 0;
      for (int ch = 0; ch < c; ++ch) weighted_value[ch][k] = 0;
    }
  }
};

// Chunks of at least 16384 samples, larger for big bases so that the per-chunk partial sums
// (one coefficient vector or Gram matrix per chunk) stay a small fraction of the work.
size_t chunk_size(size_t basis_size, size_t per_sample_cost) {
  return std::max<size_t>(16384, 4 * basis_size * per_sample_cost);
}

}  // namespace

std::vector<double> project_onto_basis(const Basis& basis, const Target& target, int threads) {
  const size_t n = basis.size();
  const int c = target.channels();
  const size_t nc = n * static_cast<size_t>(c);
  auto map = [&](size_t begin, size_t end) {
    std::vector<double> lanes(nc * kLanes, 0.0);
    std::vector<double> values(n * kBatch);
    SampleBatch batch;
    for (size_t b = begin; b < end; b += kBatch) {
      batch.load(target, b, std::min(end, b + kBatch));
      basis.eval(std::span<const Vec3>(batch.dirs, batch.padded), values.data(), kBatch);
      for (size_t i = 0; i < n; ++i) {
        const double* row = values.data() + i * kBatch;
        for (int ch = 0; ch < c; ++ch) {
          double* acc = lanes.data() + (i * c + ch) * kLanes;
          const double* f = batch.weighted_value[ch];
          for (size_t k = 0; k < batch.padded; k += kLanes) {
            for (size_t j = 0; j < kLanes; ++j) acc[j] += row[k + j] * f[k + j];
          }
        }
      }
    }
    std::vector<double> sum(nc);
    for (size_t i = 0; i < nc; ++i) {
      const double* a = lanes.data() + i * kLanes;
      sum[i] = ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
    }
    return sum;
  };
  auto combine = [](std::vector<double> a, const std::vector<double>& b) {
    if (a.empty()) return b;
    for (size_t i = 0; i < a.size(); ++i) a[i] += b[i];
    return a;
  };
  std::vector<double> result =
      parallel_reduce(target.size(), chunk_size(n, 1), threads, std::vector<double>{}, map, combine);
  if (result.empty()) result.assign(nc, 0.0);
  return result;
}

Result<std::vector<double>> least_squares_onto_basis(const Basis& basis, const Target& target, int threads,
                                                     FitSummary* summary) {
  const size_t n = basis.size();
  const int c = target.channels();
  if (target.size() == 0) return Status::Invalid("the target has no samples in the domain");
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  struct Normal {
    Eigen::MatrixXd gram, rhs;
  };
  // Four basis batches side by side make one GEMM of width 256: fewer, larger updates.
  constexpr size_t kGroup = 4 * kBatch;
  auto map = [&](size_t begin, size_t end) {
    Normal normal{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, c)};
    RowMatrix values(n, kGroup);
    RowMatrix weighted(n, kGroup);
    Eigen::MatrixXd f(kGroup, c);
    SampleBatch batch;
    for (size_t g = begin; g < end; g += kGroup) {
      values.setZero();
      f.setZero();
      Eigen::VectorXd w = Eigen::VectorXd::Zero(kGroup);
      const size_t group_end = std::min(end, g + kGroup);
      for (size_t b = g, col = 0; b < group_end; b += kBatch, col += kBatch) {
        batch.load(target, b, std::min(group_end, b + kBatch));
        basis.eval(std::span<const Vec3>(batch.dirs, batch.padded), values.data() + col, kGroup);
        for (size_t k = 0; k < batch.padded; ++k) {
          w[col + k] = batch.weight[k];
          for (int ch = 0; ch < c; ++ch) f(col + k, ch) = batch.weighted_value[ch][k];
        }
      }
      weighted = values * w.asDiagonal();
      normal.gram.noalias() += weighted * values.transpose();
      normal.rhs.noalias() += values * f;
    }
    return normal;
  };
  auto combine = [](Normal a, const Normal& b) {
    if (a.gram.size() == 0) return b;
    a.gram += b.gram;
    a.rhs += b.rhs;
    return a;
  };
  Normal normal = parallel_reduce(target.size(), chunk_size(n, n), threads, Normal{}, map, combine);
  const double mean_diag = std::max(normal.gram.trace() / static_cast<double>(n), 1e-300);
  normal.gram.diagonal().array() += 1e-12 * mean_diag;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(normal.gram);
  if (ldlt.info() != Eigen::Success) return Status::Numerical("least-squares basis fit: LDLT factorization failed");
  const Eigen::MatrixXd x = ldlt.solve(normal.rhs);
  if (ldlt.info() != Eigen::Success || !x.allFinite()) {
    return Status::Numerical("least-squares basis fit: the normal equations have no finite solution");
  }
  if (summary) {
    char note[96];
    std::snprintf(note, sizeof note, "Gram matrix %zux%zu, reciprocal condition estimate %.3g", n, n, ldlt.rcond());
    summary->notes.push_back(note);
  }
  std::vector<double> result(n * c);
  for (size_t i = 0; i < n; ++i) {
    for (int ch = 0; ch < c; ++ch) result[i * c + ch] = x(static_cast<Eigen::Index>(i), ch);
  }
  return result;
}

}  // namespace sphc
