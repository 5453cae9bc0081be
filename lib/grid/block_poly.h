// Polynomials in the pixel coordinates of an input block, for the closed-form block sums of the
// least-squares grid fit (grid/least_squares.h, grid/blended_blocks.h).
#pragma once

namespace sphc {

// A polynomial in a block's pixel coordinates (a, b) in [0, 1]^2: c[p][q] multiplies a^p b^q.
template <int N>
struct BlockPoly {
  double c[N][N] = {};

  double at(double a, double b) const {
    double sum = 0, ap = 1;
    for (int p = 0; p < N; ++p, ap *= a) {
      double bq = 1;
      for (int q = 0; q < N; ++q, bq *= b) sum += c[p][q] * ap * bq;
    }
    return sum;
  }
  // The sum over the block's samples, from the power sums sa[p] = sum_i a_i^p, sb likewise.
  double block_sum(const double* sa, const double* sb) const {
    double sum = 0;
    for (int p = 0; p < N; ++p) {
      for (int q = 0; q < N; ++q) sum += c[p][q] * sa[p] * sb[q];
    }
    return sum;
  }
};

template <int N, int M>
BlockPoly<N + M - 1> operator*(const BlockPoly<N>& x, const BlockPoly<M>& y) {
  BlockPoly<N + M - 1> r;
  for (int p = 0; p < N; ++p) {
    for (int q = 0; q < N; ++q) {
      for (int s = 0; s < M; ++s) {
        for (int t = 0; t < M; ++t) r.c[p + s][q + t] += x.c[p][q] * y.c[s][t];
      }
    }
  }
  return r;
}

// p + d.
inline BlockPoly<2> offset(BlockPoly<2> p, double d) {
  p.c[0][0] += d;
  return p;
}

// The bilinear interpolation of corner values v00 (a = b = 0), v10, v01, v11.
inline BlockPoly<2> bilinear(double v00, double v10, double v01, double v11) {
  BlockPoly<2> r;
  r.c[0][0] = v00;
  r.c[1][0] = v10 - v00;
  r.c[0][1] = v01 - v00;
  r.c[1][1] = v11 - v10 - v01 + v00;
  return r;
}

}  // namespace sphc
