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
// only the values of such a block; its per-sample work is smaller than a plain pass's. The two
// measured points also give the interpolation's second-order error, whose mean over the block is
// taken out of the interpolated coordinates.
//
// Where a model gives its local form chart-wide (ChartGrid, grid/grid_model.h), a block whose
// corners lie in several patches of one chart passes the same checks on the chart coordinates
// and is summed row by row: along a row the interpolated coordinates are linear in the column,
// so the row splits into runs of one patch where they cross a patch border, each run summed
// from power sums of its columns. Otherwise a block whose corners change patch only across its
// columns (rows) is split in two, else in four; one whose interpolation error is too large is
// split in two where that suffices, else in four; samples of refused 2 x 2 blocks take their
// own local points.
//
// What this changes: each sample's taps are evaluated at interpolated local coordinates, which
// are off by at most about kMaxLocalError (the error of bilinear interpolation is largest at a
// block's centre and edge midpoints, and both are measured), and samples that this error or
// the second-order bulge of the block edges puts in a neighbouring patch take the weights of
// the patch they are summed into, continued beyond it (the interpolations are continuous, so
// the two agree on the border). tests/grid compares the solved values
// with kPerSample on every grid model; docs/grids.md gives the measured differences on real
// maps.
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
