// Separable 2D wavelet transforms by lifting (Sweldens 1998) for `wavelet2d`: the survey's
// suggestion (Sec. 3.8) of a standard planar transform on the charts of a grid mapping.
//
// Bases (all with symmetric extension at the chart borders, so any length works and border
// texels get no wrap-around artefacts):
//   haar    d = x1 - x0, s = x0 + d/2                        (s is the pair's mean)
//   cdf53   d = x1 - (x0 + x2)/2, s = x0 + (d_-1 + d)/4       (LeGall 5/3)
//   cdf97   the four CDF 9/7 lifting steps (Daubechies and Sweldens 1998), then s /= K, d *= K
// Normalization: every basis has low-pass DC gain 1, so coarse coefficients are local means in
// the units of f (f16-friendly); the transforms are not orthonormal, which is why the budget
// weighs coefficients by their synthesis norm (subband_energy_weights).
// Layout: Mallat, in place on an n x n chart (n a power of two), `levels` octaves.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace sphc {

enum class WaveletBasis : uint8_t { kHaar = 0, kCdf53 = 1, kCdf97 = 2 };
std::string_view to_string(WaveletBasis b);

void forward_1d(WaveletBasis basis, double* x, int n, int stride, std::vector<double>& scratch);
void inverse_1d(WaveletBasis basis, double* x, int n, int stride, std::vector<double>& scratch);

// In place on data[j * n + i].
void forward_2d(WaveletBasis basis, double* data, int n, int levels);
void inverse_2d(WaveletBasis basis, double* data, int n, int levels);

// The subband of coefficient (i, j) in Mallat layout: 0 for the coarse LL, else
// 1 + 3 * octave + orientation (orientation 0: high in x, 1: high in y, 2: both; octave 0 is
// the finest).
int subband_of(int n, int levels, int i, int j);
inline int subband_count(int levels) { return 1 + 3 * levels; }
// Squared L2 norm (sum over texels) of the synthesis function of one unit coefficient in each
// subband, measured by inverse-transforming an impulse near the chart centre.
std::vector<double> subband_energy_weights(WaveletBasis basis, int n, int levels);

}  // namespace sphc
