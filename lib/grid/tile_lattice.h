// Values at the pixels of one input tile (grid/input_tiles.h) and of the first column and row
// past it, each computed (one inverse mapping) at most once, as the tile's blocks and their
// splits ask for them: a block's corners are its first pixel and the first pixel past it, so
// they are shared with its neighbours, and a parent's centre and edge midpoints are its
// children's corners. The column past a tile is the next tile's first, kept when the walk moves
// on along the band. Used by the block walks of both grid fits: the least-squares fit keeps
// local points (grid/least_squares.cpp), the area fit cells (grid/cell_walk.h).
#pragma once

#include <cstdint>

#include "grid/input_tiles.h"

namespace sphc {

template <class Value>
class TileLattice {
 public:
  static constexpr int kSide = InputTiles::kTile + 1;

  // Moves to the tile holding block b (tiles are kTile-aligned; the walk goes along a band).
  // Entries of earlier tiles are told apart by their tile number, so moving on clears nothing.
  void enter(const InputTiles::Block& b) {
    const int ti = b.i0 - b.i0 % InputTiles::kTile, tj = b.j0 - b.j0 % InputTiles::kTile;
    if (b.face == face_ && tj == tj_ && ti == ti_) return;
    const bool next = b.face == face_ && tj == tj_ && ti == ti_ + InputTiles::kTile;
    ++tile_;
    if (next) {
      for (int y = 0; y < kSide; ++y) {
        const Entry& kept = entries_[y * kSide + kSide - 1];
        if (kept.tile == tile_ - 1) entries_[y * kSide] = {kept.value, tile_};
      }
    }
    face_ = b.face;
    ti_ = ti;
    tj_ = tj;
  }

  // The value at pixel (i, j) of the current tile's face, i - ti in [0, kTile], likewise j:
  // compute(face, i, j) the first time it is asked for.
  template <class Compute>
  const Value& at(int i, int j, Compute&& compute) {
    Entry& e = entries_[(j - tj_) * kSide + (i - ti_)];
    if (e.tile != tile_) e = {compute(face_, i, j), tile_};
    return e.value;
  }

 private:
  struct Entry {
    Value value;
    uint64_t tile = 0;  // the tile it was computed in; tile_ counts from 1
  };
  int face_ = -1, ti_ = -1, tj_ = -1;
  uint64_t tile_ = 0;
  Entry entries_[kSide * kSide];
};

}  // namespace sphc
