// Associated Legendre recurrences shared by the SH family (survey Sec. 4.2, Eq. 11-12) and its
// shifted relatives (HSH Sec. 4.3, generalized H Sec. 4.4).
//
// Stability: the survey's Eq. 12 with K_l^m = sqrt((2l+1)(l-m)!/(4 pi (l+m)!)) overflows its
// factorials near l = 85 in double, and Listing 9 divides by sin(theta), which is 0 at the poles.
// Here both go away:
//  * The normalization is folded into the recurrence (Q = K P is computed directly): ratios of
//    neighbouring K's are square roots of small rationals, so nothing grows like a factorial.
//  * The factor sin^m(theta) cos(m phi) is never formed from sin(theta) and phi: it is
//    Re((x + i y)^m) for a unit direction, a product of bounded numbers that underflows to 0 at
//    the poles (the right limit). Shifted arguments t = a z - b use (X + iY) = g (x + iy), with a
//    scale g = sqrt(1 - t^2) / sin(theta) written without any division by sin(theta).
// What remains, Qt_l^m(t) = Q_l^m(t) / (1 - t^2)^(m/2), is a polynomial in t evaluated by
//   Qt_m^m     = (-1)^m sqrt((2m+1)/(2m)) Qt_{m-1}^{m-1}          (Condon-Shortley phase, Eq. 12a)
//   Qt_{m+1}^m = sqrt(2m+3) t Qt_m^m                               (Eq. 12b, normalized)
//   Qt_l^m     = a_lm (t Qt_{l-1}^m - b_lm Qt_{l-2}^m)             (Eq. 12c, normalized)
//   a_lm = sqrt((4l^2 - 1) / (l^2 - m^2)),  b_lm = sqrt(((l-1)^2 - m^2) / (4 (l-1)^2 - 1)).
#pragma once

#include <cstddef>
#include <vector>

namespace sphc {

// Coefficient order of the SH-like bases: i = l (l + 1) + m, m in [-l, l].
inline constexpr size_t sh_index(int l, int m) { return static_cast<size_t>(l) * (l + 1) + m; }

class LegendreTable {
 public:
  // q00 is Qt_0^0: 1 / sqrt(4 pi) for the sphere, 1 / sqrt(2 pi) for hemispherical bases.
  LegendreTable(int bands, double q00);
  int bands() const { return bands_; }
  double diagonal(int m) const { return diagonal_[m]; }  // Qt_m^m
  double a(int l, int m) const { return a_[sh_index(l, m)]; }
  double b(int l, int m) const { return b_[sh_index(l, m)]; }

  // The real harmonics at `count` points into values[sh_index(l, m) * stride + k]:
  //   m = 0:  Qt_l^0(t)
  //   m > 0:  sqrt(2) Qt_l^m(t) Re((X + iY)^m)      m < 0:  sqrt(2) Qt_l^|m|(t) Im((X + iY)^|m|)
  // X + iY must be sqrt(1 - t^2) e^(i phi). count <= kMaxBatch.
  void harmonics(size_t count, const double* t, const double* X, const double* Y, double* values,
                 size_t stride) const;

  // Qt_l^m at `count` arguments (one (l, m), any t): out[k] = Qt_l^m(t[k]). count <= kMaxBatch.
  void single(int l, int m, size_t count, const double* t, double* out) const;

  static constexpr size_t kMaxBatch = 64;

 private:
  int bands_;
  std::vector<double> diagonal_, a_, b_;
};

// Lanczos window of Eq. 10 for band l of n: sin(pi l / n) n / (pi l), 1 at l = 0.
double lanczos_window(int l, int n);

}  // namespace sphc
