#include "poly/legendre.h"

#include <cmath>

#include "core/sphere.h"

namespace sphc {

LegendreTable::LegendreTable(int bands, double q00) : bands_(bands) {
  const size_t n = static_cast<size_t>(bands) * bands;
  diagonal_.assign(bands, 0.0);
  a_.assign(n, 0.0);
  b_.assign(n, 0.0);
  double q = q00;
  for (int m = 0; m < bands; ++m) {
    if (m > 0) q *= -std::sqrt((2.0 * m + 1) / (2.0 * m));
    diagonal_[m] = q;
    for (int l = m + 2; l < bands; ++l) {
      const double l2 = static_cast<double>(l) * l, m2 = static_cast<double>(m) * m;
      const double lm1 = l - 1.0;
      a_[sh_index(l, m)] = std::sqrt((4 * l2 - 1) / (l2 - m2));
      b_[sh_index(l, m)] = std::sqrt((lm1 * lm1 - m2) / (4 * lm1 * lm1 - 1));
    }
  }
}

void LegendreTable::harmonics(size_t count, const double* t, const double* X, const double* Y, double* values,
                              size_t stride) const {
  double cos_m[kMaxBatch], sin_m[kMaxBatch], p0[kMaxBatch], p1[kMaxBatch], p2[kMaxBatch];
  for (size_t k = 0; k < count; ++k) cos_m[k] = 1, sin_m[k] = 0;
  const double sqrt2 = std::sqrt(2.0);
  for (int m = 0; m < bands_; ++m) {
    if (m > 0) {
      // (X + iY)^m from (X + iY)^(m-1): bounded, no trigonometry, no division.
      for (size_t k = 0; k < count; ++k) {
        const double c = cos_m[k] * X[k] - sin_m[k] * Y[k];
        const double s = sin_m[k] * X[k] + cos_m[k] * Y[k];
        cos_m[k] = c;
        sin_m[k] = s;
      }
    }
    const double scale = m == 0 ? 1.0 : sqrt2;
    auto emit = [&](int l, const double* p) {
      if (m == 0) {
        double* row = values + sh_index(l, 0) * stride;
        for (size_t k = 0; k < count; ++k) row[k] = p[k];
      } else {
        double* cos_row = values + sh_index(l, m) * stride;
        double* sin_row = values + sh_index(l, -m) * stride;
        for (size_t k = 0; k < count; ++k) {
          cos_row[k] = scale * p[k] * cos_m[k];
          sin_row[k] = scale * p[k] * sin_m[k];
        }
      }
    };
    const double d = diagonal_[m];
    for (size_t k = 0; k < count; ++k) p0[k] = d;
    emit(m, p0);
    if (m + 1 >= bands_) continue;
    const double c1 = std::sqrt(2.0 * m + 3);
    for (size_t k = 0; k < count; ++k) p1[k] = c1 * t[k] * p0[k];
    emit(m + 1, p1);
    for (int l = m + 2; l < bands_; ++l) {
      const double al = a(l, m), bl = b(l, m);
      for (size_t k = 0; k < count; ++k) {
        p2[k] = al * (t[k] * p1[k] - bl * p0[k]);
        p0[k] = p1[k];
        p1[k] = p2[k];
      }
      emit(l, p1);
    }
  }
}

void LegendreTable::single(int l, int m, size_t count, const double* t, double* out) const {
  double p0[kMaxBatch], p1[kMaxBatch];
  const double d = diagonal_[m];
  for (size_t k = 0; k < count; ++k) p0[k] = d;
  if (l == m) {
    for (size_t k = 0; k < count; ++k) out[k] = p0[k];
    return;
  }
  const double c1 = std::sqrt(2.0 * m + 3);
  for (size_t k = 0; k < count; ++k) p1[k] = c1 * t[k] * p0[k];
  for (int j = m + 2; j <= l; ++j) {
    const double aj = a(j, m), bj = b(j, m);
    for (size_t k = 0; k < count; ++k) {
      const double p2 = aj * (t[k] * p1[k] - bj * p0[k]);
      p0[k] = p1[k];
      p1[k] = p2;
    }
  }
  for (size_t k = 0; k < count; ++k) out[k] = p1[k];
}

double lanczos_window(int l, int n) {
  if (l == 0) return 1.0;
  const double x = kPi * l / n;
  return std::sin(x) / x;
}

}  // namespace sphc
