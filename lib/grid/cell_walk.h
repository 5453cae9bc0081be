// The area fit's inner loop: every target sample with the support whose cell holds it, in runs
// of consecutive samples of one cell.
//
// On a tiled input (grid/input_tiles.h) a block is given to one cell whole, without looking at
// the samples inside it, when its four corners and its centre lie in that cell. The corners are
// the block's first pixel and the first pixel past it in each direction (the face's last pixel
// at its edge; a block one sample wide has one column of corners), so that neighbouring blocks
// share them, and every cell() is computed once per tile (grid/tile_lattice.h). A block of at
// most 2 x 2 is given whole when its own samples agree, else each sample goes to its own cell.
// A refused block whose left corners lie in one cell and right corners in another is split in
// two across its columns (a cell border crosses it top to bottom), likewise across its rows;
// otherwise in four. Most cells are convex in their chart and a block is a near-affine image of
// a square there, so a block whose corners share a cell lies inside it up to a second-order
// bulge of its edges. Cells that are not convex (GridModel::convex_cell; the polar grids' pole
// cells, whose border the interpolation weights notch) are given a block only when the block's
// whole border lies in them. tests/grid measures how many samples the walk assigns differently
// from cell() on every grid model.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "grid/grid_model.h"
#include "grid/input_tiles.h"
#include "grid/tile_lattice.h"
#include "target/target.h"

namespace sphc {

class CellWalk {
 public:
  CellWalk(const Target& target, const GridModel& model)
      : target_(target), model_(model), tiles_(target, model.support_count()) {}

  bool tiled() const { return tiles_.tiled(); }
  size_t unit_count() const { return tiles_.unit_count(); }
  size_t samples_per_unit() const { return tiles_.samples_per_unit(); }

  // Calls visit(cell, s, n) for runs of n samples s, s + 1, ..., s + n - 1 of one cell, each
  // sample of units [begin, end) once. Runs longer than one sample are a block's row: they
  // occur only on tiled inputs, whose samples are the image's pixels in order.
  template <class Visit>
  void walk(size_t begin, size_t end, Visit&& visit) const {
    using Split = InputTiles::Split;
    TileLattice<uint32_t> lattice;
    auto cell = [&](int i, int j) {
      return lattice.at(i, j, [&](int face, int pi, int pj) { return model_.cell(tiles_.direction(face, pi, pj)); });
    };
    auto take = [&](const InputTiles::Block& b) {
      lattice.enter(b);
      const int e_i = b.small() || b.i1 - b.i0 == 1 ? b.i1 - 1 : std::min(b.i1, tiles_.width() - 1);
      const int e_j = b.small() || b.j1 - b.j0 == 1 ? b.j1 - 1 : std::min(b.j1, tiles_.height() - 1);
      const uint32_t c = cell(b.i0, b.j0), right = cell(e_i, b.j0), below = cell(b.i0, e_j), far = cell(e_i, e_j);
      const bool corners = c == right && c == below && c == far;
      if (corners && (b.small() || c == cell(b.centre_i(), b.centre_j())) &&
          (model_.convex_cell(c) || border_in(b, e_i, e_j, c, cell))) {
        for (int j = b.j0; j < b.j1; ++j) visit(c, tiles_.index(b.face, b.i0, j), static_cast<size_t>(b.i1 - b.i0));
        return Split::kNone;
      }
      if (b.small()) {
        for (int j = b.j0; j < b.j1; ++j) {
          for (int i = b.i0; i < b.i1; ++i) visit(cell(i, j), tiles_.index(b.face, i, j), size_t{1});
        }
        return Split::kNone;
      }
      if (!corners && c == below && right == far) return Split::kColumns;
      if (!corners && c == right && below == far) return Split::kRows;
      return Split::kBoth;
    };
    tiles_.walk(begin, end, take, [&](size_t s) { visit(model_.cell(target_.direction(s)), s, size_t{1}); });
  }

 private:
  // Whether the border of block b, corners (i0, j0) and (e_i, e_j), lies in cell c: a region of
  // another cell inside the block reaches past it, through the border (cells are larger than
  // blocks).
  template <class Cell>
  static bool border_in(const InputTiles::Block& b, int e_i, int e_j, uint32_t c, Cell& cell) {
    for (int i = b.i0; i <= e_i; ++i) {
      if (cell(i, b.j0) != c || cell(i, e_j) != c) return false;
    }
    for (int j = b.j0; j <= e_j; ++j) {
      if (cell(b.i0, j) != c || cell(e_i, j) != c) return false;
    }
    return true;
  }

  const Target& target_;
  const GridModel& model_;
  InputTiles tiles_;
};

}  // namespace sphc
