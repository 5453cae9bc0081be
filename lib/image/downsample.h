// Halving an image's resolution by 2x2 box averages: the coarse copies that auto-selection
// screens candidates on (eval/auto_select.h).
//
// The unweighted block mean is the orthogonal projection of the fine pixels onto block
// constants under the per-pixel RMSE's inner product, so for any model m:
//   rmse_fine(f, m)^2 = rmse_coarse(P f, P m)^2 + mean over blocks of the residual's variance,
// which is why a copy's error bounds the full image's error from below (up to the difference
// between P m and m at the block centres, small where the model is smooth within a block).
#pragma once

#include <optional>

#include "image/spherical_image.h"

namespace sphc {

// The image at half the width and height (cube: half the face size), each pixel the mean of its
// 2x2 block; nullopt when a dimension is odd or smaller than 2 (no exact halving).
std::optional<SphericalImage> halve_resolution(const SphericalImage& image);

}  // namespace sphc
