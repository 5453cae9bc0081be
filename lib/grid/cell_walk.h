// The area fit's inner loop: every target sample with the support whose cell holds it.
//
// On a tiled input (grid/input_tiles.h) a block whose four corner samples and centre lie in
// one cell is given to that cell whole, without further cell() calls; a 2 x 2 block is given
// whole when its four samples agree. Most cells are convex in their chart and a block is a
// near-affine image of a square there, so a block whose corners share a cell lies inside it up
// to a second-order bulge of its edges; the polar grids' pole cells are not convex (their
// border with the first row is scalloped by the interpolation weights), so a few samples there
// can be given to a neighbour. tests/grid measures how many samples the shortcut assigns
// differently from cell() on every grid model.
#pragma once

#include <cstddef>
#include <cstdint>

#include "grid/grid_model.h"
#include "grid/input_tiles.h"
#include "target/target.h"

namespace sphc {

class CellWalk {
 public:
  CellWalk(const Target& target, const GridModel& model)
      : target_(target), model_(model), tiles_(target, model.support_count()) {}

  bool tiled() const { return tiles_.tiled(); }
  size_t unit_count() const { return tiles_.unit_count(); }
  size_t samples_per_unit() const { return tiles_.samples_per_unit(); }

  // Calls visit(cell, s) for every sample s of units [begin, end).
  template <class Visit>
  void walk(size_t begin, size_t end, Visit&& visit) const {
    auto cell = [&](int face, int i, int j) { return model_.cell(tiles_.direction(face, i, j)); };
    auto take = [&](const InputTiles::Block& b) {
      const uint32_t c = cell(b.face, b.i0, b.j0);
      const bool one_cell = c == cell(b.face, b.i1 - 1, b.j0) && c == cell(b.face, b.i0, b.j1 - 1) &&
                            c == cell(b.face, b.i1 - 1, b.j1 - 1) &&
                            (b.small() || c == cell(b.face, b.centre_i(), b.centre_j()));
      if (!one_cell) return InputTiles::Split::kBoth;
      for (int j = b.j0; j < b.j1; ++j) {
        for (int i = b.i0; i < b.i1; ++i) visit(c, tiles_.index(b.face, i, j));
      }
      return InputTiles::Split::kNone;
    };
    tiles_.walk(begin, end, take, [&](size_t s) { visit(model_.cell(target_.direction(s)), s); });
  }

 private:
  const Target& target_;
  const GridModel& model_;
  InputTiles tiles_;
};

}  // namespace sphc
