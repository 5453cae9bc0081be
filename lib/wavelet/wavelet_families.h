// The wavelet families (survey Sec. 3.8); register_wavelet_models (registry.h) adds them all.
#pragma once

#include <cstddef>

#include "model/registry.h"
#include "target/target.h"

namespace sphc {

ModelFamily haar_family();
ModelFamily linear_wavelet_family();
ModelFamily wavelet2d_family();

// Split levels used when a spec does not give `levels`: the smallest L whose 20 * 4^L finest
// cells number at least twice the target's samples, capped at kMaxAutoLevels so that the
// dense analysis stays below ~100 MB. Cells finer than the samples cost nothing unless kept,
// and a sun of a few pixels needs them: on blender-sunrise (1024 x 512) half the samples
// (7 levels) left haar at RMSE 31.2 at every budget, 8 levels give 0.46 / 0.13 / 0.078 at
// 4 / 8 / 16 KB (docs/wavelets.md).
inline constexpr int kMaxAutoLevels = 8;
// The most levels a fit accepts (`levels=` key); blobs may announce up to kMaxWaveletLevels.
inline constexpr int kMaxFitLevels = 9;
int auto_wavelet_levels(const Target& target);

}  // namespace sphc
