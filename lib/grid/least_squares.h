// The least-squares fit of a grid model (fit=lsq, grid_model.h): the support values x that
// minimize sum_s |sum_k w_k(s) x_k - v(s)|^2 over the target samples s, with w(s) the model's
// interpolation taps at s, from the sparse normal equations (A^T A + eps L) x = A^T b.
//
// Accumulating A^T A and A^T b needs the taps at every sample, i.e. the model's inverse
// mapping per sample, which costs as much as evaluating the model at the input's resolution
// (about 10x a plain pass over the samples). TapEvaluation::kBlocks avoids it on tiled inputs
// (grid/input_tiles.h): within one interpolation patch (GridModel::local_point) the weights are
// bilinear in the local coordinates (fx, fy), and over a small block of input pixels the local
// coordinates are nearly bilinear in the pixel position. So a block whose corners (its first
// pixel and the first pixel past it in each direction, shared with its neighbours), centre and
// the midpoint of its first row lie in one patch, and whose local coordinates at the centre and
// that midpoint are within kMaxLocalError of the bilinear interpolation of the corners', is
// summed in closed form: fx and fy are taken as that interpolation, which makes each product
// w_k w_l and w_k v a polynomial in the pixel position, and its sum over the block follows from
// power sums of the pixel coordinates and nine value moments per channel. The walk then reads
// only the values of such a block; its per-sample work is smaller than a plain pass's. A block
// whose corners change patch only across its columns (rows) is split in two, else in four.
//
// What this changes: each sample's taps are evaluated at interpolated local coordinates, which
// are off by at most about kMaxLocalError (the error of bilinear interpolation is largest at a
// block's centre and edge midpoints, and both are measured), and samples of a block that leave
// its patch by the second-order bulge of the block edges take the patch's weights continued
// beyond it. tests/grid compares the solved values with kPerSample on every grid model;
// docs/grids.md gives the measured differences on real maps.
#pragma once

#include <vector>

#include "core/status.h"
#include "grid/grid_model.h"
#include "target/target.h"

namespace sphc {

enum class TapEvaluation {
  kPerSample,  // taps() at every sample: the exact normal equations
  kBlocks,     // blocks in closed form where the input is tiled, taps() elsewhere
};

// Largest accepted error of the interpolated local coordinates, in texels (patch units).
inline constexpr double kMaxLocalError = 1e-3;

// Solves the least-squares problem for `model` on `target` into `values` (support_count() x
// channels), `threads` as in FitOptions.
Status least_squares_values(const Target& target, const GridModel& model, TapEvaluation evaluation, int threads,
                            std::vector<float>& values);

}  // namespace sphc
