#include "wavelet/lifting.h"

#include <algorithm>

namespace sphc {
namespace {

// CDF 9/7 lifting constants (Daubechies and Sweldens 1998, Table 1).
constexpr double kAlpha = -1.586134342059924, kBeta = -0.052980118572961, kGamma = 0.882911075530934,
                 kDelta = 0.443506852043971;
// DC gain of s after the four steps on a constant signal: s = 1 + 2 beta d1 + 2 delta d2 with
// d1 = 1 + 2 alpha, d2 = d1 + 2 gamma (1 + 2 beta d1). Equals the usual K = 1.2301741...
constexpr double kD1 = 1 + 2 * kAlpha;
constexpr double kS1 = 1 + 2 * kBeta * kD1;
constexpr double kD2 = kD1 + 2 * kGamma * kS1;
constexpr double kK = kS1 + 2 * kDelta * kD2;

// One predict (odd += w (even_i + even_i+1)) or update (even += w (odd_i-1 + odd_i)) step
// with symmetric extension: even_h = even_h-1 (x_n = x_n-2), odd_-1 = odd_0 (x_-1 = x_1).
void predict(double* s, double* d, int hs, int hd, double w) {
  for (int i = 0; i < hd; ++i) d[i] += w * (s[i] + s[std::min(i + 1, hs - 1)]);
}
void update(double* s, const double* d, int hs, int hd, double w) {
  for (int i = 0; i < hs; ++i) s[i] += w * (d[std::max(i - 1, 0)] + d[std::min(i, hd - 1)]);
}

}  // namespace

std::string_view to_string(WaveletBasis b) {
  switch (b) {
    case WaveletBasis::kHaar: return "haar";
    case WaveletBasis::kCdf53: return "cdf53";
    case WaveletBasis::kCdf97: return "cdf97";
  }
  return "unknown";
}

void forward_1d(WaveletBasis basis, double* x, int n, int stride, std::vector<double>& scratch) {
  if (n < 2) return;
  const int hs = (n + 1) / 2, hd = n / 2;
  scratch.resize(n);
  double* s = scratch.data();
  double* d = s + hs;
  for (int i = 0; i < hs; ++i) s[i] = x[2 * i * stride];
  for (int i = 0; i < hd; ++i) d[i] = x[(2 * i + 1) * stride];
  switch (basis) {
    case WaveletBasis::kHaar:
      for (int i = 0; i < hd; ++i) {
        d[i] -= s[i];
        s[i] += 0.5 * d[i];
      }
      break;
    case WaveletBasis::kCdf53:
      predict(s, d, hs, hd, -0.5);
      update(s, d, hs, hd, 0.25);
      break;
    case WaveletBasis::kCdf97:
      predict(s, d, hs, hd, kAlpha);
      update(s, d, hs, hd, kBeta);
      predict(s, d, hs, hd, kGamma);
      update(s, d, hs, hd, kDelta);
      for (int i = 0; i < hs; ++i) s[i] /= kK;
      for (int i = 0; i < hd; ++i) d[i] *= kK;
      break;
  }
  for (int i = 0; i < n; ++i) x[i * stride] = scratch[i];
}

void inverse_1d(WaveletBasis basis, double* x, int n, int stride, std::vector<double>& scratch) {
  if (n < 2) return;
  const int hs = (n + 1) / 2, hd = n / 2;
  scratch.resize(2 * static_cast<size_t>(n));
  double* s = scratch.data();
  double* d = s + hs;
  for (int i = 0; i < n; ++i) scratch[i] = x[i * stride];
  switch (basis) {
    case WaveletBasis::kHaar:
      for (int i = 0; i < hd; ++i) {
        s[i] -= 0.5 * d[i];
        d[i] += s[i];
      }
      break;
    case WaveletBasis::kCdf53:
      update(s, d, hs, hd, -0.25);
      predict(s, d, hs, hd, 0.5);
      break;
    case WaveletBasis::kCdf97:
      for (int i = 0; i < hs; ++i) s[i] *= kK;
      for (int i = 0; i < hd; ++i) d[i] /= kK;
      update(s, d, hs, hd, -kDelta);
      predict(s, d, hs, hd, -kGamma);
      update(s, d, hs, hd, -kBeta);
      predict(s, d, hs, hd, -kAlpha);
      break;
  }
  for (int i = 0; i < hs; ++i) x[2 * i * stride] = s[i];
  for (int i = 0; i < hd; ++i) x[(2 * i + 1) * stride] = d[i];
}

void forward_2d(WaveletBasis basis, double* data, int n, int levels) {
  std::vector<double> scratch;
  for (int l = 0; l < levels; ++l) {
    const int m = n >> l;
    if (m < 2) break;
    for (int j = 0; j < m; ++j) forward_1d(basis, data + static_cast<size_t>(j) * n, m, 1, scratch);
    for (int i = 0; i < m; ++i) forward_1d(basis, data + i, m, n, scratch);
  }
}

void inverse_2d(WaveletBasis basis, double* data, int n, int levels) {
  std::vector<double> scratch;
  for (int l = levels - 1; l >= 0; --l) {
    const int m = n >> l;
    if (m < 2) continue;
    for (int i = 0; i < m; ++i) inverse_1d(basis, data + i, m, n, scratch);
    for (int j = 0; j < m; ++j) inverse_1d(basis, data + static_cast<size_t>(j) * n, m, 1, scratch);
  }
}

int subband_of(int n, int levels, int i, int j) {
  for (int l = 0; l < levels; ++l) {
    const int h = (n >> l) / 2;
    if (h < 1) break;
    if (i >= h || j >= h) {
      const int orientation = (i >= h && j >= h) ? 2 : (i >= h ? 0 : 1);
      return 1 + 3 * l + orientation;
    }
  }
  return 0;
}

std::vector<double> subband_energy_weights(WaveletBasis basis, int n, int levels) {
  std::vector<double> weights(subband_count(levels), 0.0);
  std::vector<double> impulse(static_cast<size_t>(n) * n);
  for (int band = 0; band < subband_count(levels); ++band) {
    // A representative coefficient: the centre of the band's block.
    int i = 0, j = 0;
    if (band == 0) {
      const int h = std::max(1, n >> levels);
      i = j = h / 2;
    } else {
      const int l = (band - 1) / 3, orientation = (band - 1) % 3;
      const int h = (n >> l) / 2;
      i = (orientation == 1 ? 0 : h) + h / 2;
      j = (orientation == 0 ? 0 : h) + h / 2;
    }
    std::fill(impulse.begin(), impulse.end(), 0.0);
    impulse[static_cast<size_t>(j) * n + i] = 1.0;
    inverse_2d(basis, impulse.data(), n, levels);
    double e = 0;
    for (double v : impulse) e += v * v;
    weights[band] = e;
  }
  return weights;
}

}  // namespace sphc
