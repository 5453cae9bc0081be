// The Haar transform of one 4-split on the sphere (survey Sec. 3.8, Eq. 4), area-weighted.
//
// Survey's H is orthonormal only when the four children have equal area; on the icosahedral
// split they do not (the centre child of a face is about 10 % larger than a corner child, and
// the ratio changes with level and position). We keep H's structure and make it orthonormal in
// L2(S^2) for the actual areas a_0..a_3 (A = sum):
//   scaling   phi_T  = 1_T / sqrt(A)                         -> row q = (sqrt(a_c / A))
//   wavelet 0 ~ 1_{T0 u T1} / (a0 + a1) - 1_{T2 u T3} / (a2 + a3)
//   wavelet 1 ~ 1_{T0} / a0 - 1_{T1} / a1
//   wavelet 2 ~ 1_{T2} / a2 - 1_{T3} / a3
// each normalized; with equal areas the matrix is exactly the survey's H.
//
// Stored values are mean-normalized: lambda is the area-weighted MEAN of f over the cell (not
// the orthonormal coefficient <f, phi_T> = sqrt(A) * mean, which would grow by 2 per level up
// the tree) and delta_k = <f, psi_k> / sqrt(A). Then every stored value has the units of f
// (good for f16), a tree that stops early returns the cell mean, and the squared L2 error of
// dropping delta_k is exactly A * delta_k^2 (Parseval).
#pragma once

#include <array>

namespace sphc {

struct HaarSplit {
  // Orthonormal 4x4 matrix; row 0 is q, rows 1..3 the wavelets, columns the children.
  std::array<std::array<double, 4>, 4> orthonormal;
  // delta_k = sum_c analysis[k][c] * mean_c (k = 0..2).
  std::array<std::array<double, 4>, 3> analysis;
  // mean_c = mean_parent + sum_k synthesis[k][c] * delta_k.
  std::array<std::array<double, 4>, 3> synthesis;
};

// Child areas (any positive scale) in the survey's child order.
HaarSplit haar_split(const std::array<double, 4>& child_areas);

}  // namespace sphc
