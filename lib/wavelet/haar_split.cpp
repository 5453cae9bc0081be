#include "wavelet/haar_split.h"

#include <cmath>

namespace sphc {

HaarSplit haar_split(const std::array<double, 4>& a) {
  const double total = a[0] + a[1] + a[2] + a[3];
  const double a01 = a[0] + a[1], a23 = a[2] + a[3];
  std::array<double, 4> s;  // sqrt of the children's areas
  for (int c = 0; c < 4; ++c) s[c] = std::sqrt(a[c]);
  HaarSplit h;
  auto& m = h.orthonormal;
  // In the orthonormal child basis phi_c = 1_{Tc} / sqrt(a_c), the indicator 1_{Tc} has the
  // coordinate s_c; each row below is a normalized combination of those.
  for (int c = 0; c < 4; ++c) m[0][c] = s[c] / std::sqrt(total);
  const double n0 = std::sqrt(1.0 / a01 + 1.0 / a23);
  m[1] = {s[0] / a01 / n0, s[1] / a01 / n0, -s[2] / a23 / n0, -s[3] / a23 / n0};
  const double n1 = std::sqrt(1.0 / a[0] + 1.0 / a[1]);
  m[2] = {1.0 / s[0] / n1, -1.0 / s[1] / n1, 0.0, 0.0};
  const double n2 = std::sqrt(1.0 / a[2] + 1.0 / a[3]);
  m[3] = {0.0, 0.0, 1.0 / s[2] / n2, -1.0 / s[3] / n2};
  // Coefficient <f, psi_k> = sum_c m[k][c] * s_c * mean_c; divided by sqrt(A) for storage.
  // Synthesis: the orthonormal child coefficient is sum_k m[k][c] * coefficient_k; dividing by
  // s_c gives the child's mean, and row 0 contributes exactly the parent's mean.
  for (int k = 0; k < 3; ++k) {
    for (int c = 0; c < 4; ++c) {
      h.analysis[k][c] = m[k + 1][c] * s[c] / std::sqrt(total);
      h.synthesis[k][c] = m[k + 1][c] * std::sqrt(total) / s[c];
    }
  }
  return h;
}

}  // namespace sphc
