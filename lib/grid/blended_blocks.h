// The least-squares block sums (grid/least_squares.h) where a grid model's interpolation is a
// blend of two local forms (GridModel::blended_local_point: the sphere's hemisphere pair in its
// band |z| < 1/n, where both charts contribute and no single patch holds the taps).
//
// In one piece of the blend (both patches and the piece the same) a sample's taps are the first
// patch's, weighted t, and the second's, weighted 1 - t, each patch's weights bilinear in its
// local coordinates. A block of input pixels whose corners, centre and first-row midpoint lie in
// one piece, and whose t and local coordinates (both points') at the centre and that midpoint are
// within kMaxLocalError of the bilinear interpolation of the corners' (checked on every block, also
// the smallest, unlike the patch blocks: the elliptic square's corners are in the band), is summed,
// as least_squares.cpp sums a block of one patch: t and the local coordinates are taken as that
// interpolation, so every weight is a polynomial in the block's pixel coordinates (degree 3 in
// each: t times a bilinear basis function of (fx, fy)), and the sums of the products of two
// weights and of a weight and a value follow in closed form from power sums of the pixel
// coordinates (to degree 6) and the value moments sum a^p b^q v (p, q <= 3); on blocks of at most
// 16 samples the same products are summed sample by sample, which is cheaper there. The sums go
// into the Gram matrix of the piece's eight basis functions, kept per piece for the chunk; at its
// end the piece's dense block of the normal equations (at most 8 x 8) is W^T G W, W the two
// patches' taps at their unit corners.
//
// What this changes against taps() at every sample is what the patch blocks change (the
// interpolation error, bounded by the checks, and samples in a block's second-order bulge beyond
// its piece taking the piece's formula continued); tests/grid/test_grid_blended_blocks.cpp
// compares the two.
#pragma once

#include <cstdint>
#include <functional>
#include <unordered_map>
#include <vector>

#include "core/tap.h"
#include "grid/grid_model.h"
#include "grid/input_tiles.h"
#include "grid/tile_lattice.h"
#include "target/target.h"

namespace sphc {

class BlendedBlocks {
 public:
  // Blocks of at most this many samples are summed sample by sample: the closed form's fixed
  // cost (the basis polynomials and their Gram matrix) is that of about 16 samples.
  static constexpr int kMaxSamplesOneByOne = 16;

  // `max_samples_one_by_one` other than the default only to compare the two ways in tests.
  BlendedBlocks(const Target& target, const GridModel& model, const InputTiles& tiles,
                int max_samples_one_by_one = kMaxSamplesOneByOne);

  // Adds block b in closed form and returns kNone when it passes the checks above; else adds
  // nothing and says how to split it: across its columns when its left corners are in one piece
  // (or have no blend) and its right ones in another, across its rows likewise, else in four.
  InputTiles::Split add_block(const InputTiles::Block& b);

  // A dense block of the normal equations over n supports: products[a * kMaxTaps + b],
  // rhs[a * channels + ch].
  using DenseBlock = std::function<void(const uint32_t* index, int n, const double* products, const double* rhs)>;
  // Gives every piece's block, in the order the walk met the pieces.
  void finish(const DenseBlock& add) const;

  // The blended point at pixel (i, j) of the current block's tile (computed once per tile, as
  // add_block() asks for it); false where the model has none.
  bool at(int i, int j, BlendedLocalPoint* p);

 private:
  // The two patches' bilinear basis functions, each times its chart's weight (t or 1 - t).
  static constexpr int kBasis = 8;

  struct Piece {
    LocalPoint::Patch first, second;
    int piece = 0;
    bool operator==(const Piece&) const = default;
  };
  struct PieceHash {
    size_t operator()(const Piece& p) const;
  };
  struct PieceSums {
    Piece piece;
    double gram[kBasis][kBasis] = {};  // upper triangle
    std::vector<double> value;          // [basis * channels + ch]
  };
  struct Entry {
    bool blended = false;
    BlendedLocalPoint point;
  };

  // The blend and both points' local coordinates over a block, bilinear in its pixel coordinates.
  struct Interpolation;

  PieceSums& sums_of(const Piece& piece);
  // Adds block b's sums to its piece's: the products of the basis functions summed sample by
  // sample (cheaper on a small block), or in closed form.
  void add_sample_by_sample(const InputTiles::Block& b, const Interpolation& f, PieceSums& sums) const;
  void add_closed_form(const InputTiles::Block& b, const Interpolation& f, PieceSums& sums);
  // The value moments of block b: moments_[(4 p + q) * channels + ch] = sum a^p b^q v.
  void add_value_moments(const InputTiles::Block& b, const Interpolation& f);
  template <int C>
  void add_row_moments(const float* v, int n, const double (*a_powers)[4], const double* b_powers, int c);

  const Target& target_;
  const GridModel& model_;
  const InputTiles& tiles_;
  int channels_;
  int max_samples_one_by_one_;
  // The blended points of the current tile and the column and row past it (grid/tile_lattice.h).
  TileLattice<Entry> lattice_;
  std::vector<PieceSums> pieces_;  // in the order the walk met them
  std::unordered_map<Piece, size_t, PieceHash> piece_index_;
  size_t last_ = 0;
  std::vector<double> moments_, row_moments_;
};

}  // namespace sphc
