#include "poly/projection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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

// Lane sums in a fixed order (the same for every chunk and thread count).
double sum_lanes(const double* a) { return ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7])); }

std::vector<double> add_partials(std::vector<double> a, const std::vector<double>& b) {
  if (a.empty()) return b;
  for (size_t i = 0; i < a.size(); ++i) a[i] += b[i];
  return a;
}

// Fourier sums of one equirect row for every order m < orders and channel, C channels:
// out[(2 m) C + ch] = sum_col cos(m phi_col) f_ch(col), out[(2 m + 1) C + ch] the same with sin.
// `f` is scratch of C * padded doubles whose tail past w stays zero. The C channels share each
// cos/sin load; four independent partial sums per channel give the compiler vector lanes (a
// fixed order: never a reassociated reduction, we build without fast-math).
template <int C>
void row_fourier(const float* row, size_t w, size_t padded, size_t orders, const double* cos_m, const double* sin_m,
                 double* f, double* out) {
  for (size_t col = 0; col < w; ++col) {
    for (int ch = 0; ch < C; ++ch) f[ch * padded + col] = static_cast<double>(row[col * C + ch]);
  }
  constexpr size_t L = 4;
  for (size_t m = 0; m < orders; ++m) {
    const double* cm = cos_m + m * padded;
    const double* sm = sin_m + m * padded;
    double a[C][L] = {}, b[C][L] = {};
    for (size_t col = 0; col < padded; col += L) {
      for (size_t j = 0; j < L; ++j) {
        const double cv = cm[col + j], sv = sm[col + j];
        for (int ch = 0; ch < C; ++ch) {
          a[ch][j] += cv * f[ch * padded + col + j];
          b[ch][j] += sv * f[ch * padded + col + j];
        }
      }
    }
    for (int ch = 0; ch < C; ++ch) {
      out[(2 * m) * C + ch] = (a[ch][0] + a[ch][1]) + (a[ch][2] + a[ch][3]);
      out[(2 * m + 1) * C + ch] = (b[ch][0] + b[ch][1]) + (b[ch][2] + b[ch][3]);
    }
  }
}

using RowFourier = void (*)(const float*, size_t, size_t, size_t, const double*, const double*, double*, double*);
RowFourier row_fourier_for(int channels) {
  switch (channels) {
    case 1: return row_fourier<1>;
    case 2: return row_fourier<2>;
    case 3: return row_fourier<3>;
    case 4: return row_fourier<4>;
    default: return nullptr;
  }
}

// Eq. 9 for a separable basis on an equirect target (Basis::separable, Target::equirect_rows).
// Row r has one theta and one solid angle Omega_r, so the sum over its texels splits:
//   c_i = sum_r Omega_r Theta_i(theta_r) sum_col A_{m_i}(phi_col) f(r, col),
// one Fourier sum per row, order |m| <= M and channel. Per texel that is 2 (M + 1) C
// multiply-adds instead of n basis values and n C multiply-adds (n = (M + 1)^2 for SH), and no
// per-texel direction. Every texel still enters with its own value: nothing is resampled.
std::vector<double> project_rows(const Basis& basis, const Target& target, const Target::EquirectRows& rows,
                                 int threads) {
  const size_t n = basis.size();
  const int c = target.channels();
  const size_t nc = n * static_cast<size_t>(c);
  std::vector<int> order(n);
  int max_m = 0;
  for (size_t i = 0; i < n; ++i) {
    order[i] = basis.azimuthal_order(i);
    max_m = std::max(max_m, std::abs(order[i]));
  }
  const size_t orders = static_cast<size_t>(max_m) + 1;
  const size_t w = rows.width(), padded = (w + kLanes - 1) / kLanes * kLanes;
  // cos(m phi) and sin(m phi) per column as (cos phi + i sin phi)^m: no trigonometry, as in the
  // per-texel path (poly/legendre.h). Zero past the last column, so padded lanes add nothing.
  std::vector<double> cos_m(orders * padded, 0.0), sin_m(orders * padded, 0.0);
  for (size_t col = 0; col < w; ++col) {
    double re = 1, im = 0;
    for (size_t m = 0; m < orders; ++m) {
      cos_m[m * padded + col] = re;
      sin_m[m * padded + col] = im;
      const double next_re = re * rows.cos_phi[col] - im * rows.sin_phi[col];
      im = im * rows.cos_phi[col] + re * rows.sin_phi[col];
      re = next_re;
    }
  }
  const RowFourier fourier_of_row = row_fourier_for(c);
  const size_t rows_per_chunk = std::max<size_t>(1, 16384 / std::max<size_t>(w, 1));
  auto map = [&](size_t begin, size_t end) {
    std::vector<double> sum(nc, 0.0);
    std::vector<double> f(static_cast<size_t>(c) * padded, 0.0);
    std::vector<double> fourier(orders * 2 * c);  // [m][cos, sin][channel]
    std::vector<double> polar(n);
    for (size_t r = begin; r < end; ++r) {
      // A row's values are contiguous (Target::EquirectRows).
      fourier_of_row(target.value(r * w), w, padded, orders, cos_m.data(), sin_m.data(), f.data(), fourier.data());
      basis.eval_polar(1, &rows.cos_theta[r], &rows.sin_theta[r], polar.data(), 1);
      for (size_t i = 0; i < n; ++i) {
        const int m = order[i];
        const double* sums = fourier.data() + (static_cast<size_t>(std::abs(m)) * 2 + (m < 0 ? 1 : 0)) * c;
        const double weight = rows.solid_angle[r] * polar[i];
        for (int ch = 0; ch < c; ++ch) sum[i * c + ch] += weight * sums[ch];
      }
    }
    return sum;
  };
  std::vector<double> result =
      parallel_reduce(rows.rows.size(), rows_per_chunk, threads, std::vector<double>{}, map, add_partials);
  if (result.empty()) result.assign(nc, 0.0);
  return result;
}

}  // namespace

std::vector<double> project_onto_basis(const Basis& basis, const Target& target, int threads) {
  const Target::EquirectRows* rows = target.equirect_rows();
  if (rows != nullptr && basis.separable() && row_fourier_for(target.channels()) != nullptr) {
    return project_rows(basis, target, *rows, threads);
  }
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
    for (size_t i = 0; i < nc; ++i) sum[i] = sum_lanes(lanes.data() + i * kLanes);
    return sum;
  };
  std::vector<double> result =
      parallel_reduce(target.size(), chunk_size(n, 1), threads, std::vector<double>{}, map, add_partials);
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
