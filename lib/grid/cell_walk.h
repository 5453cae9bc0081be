// The area fit's inner loop: every target sample with the support whose cell holds it.
//
// cell() per sample costs 3-10x the rest of a pass over the samples (atan2, sqrt, a face
// search), and the samples of one input tile mostly fall into one cell when cells are much
// larger than input pixels, which is what a byte budget gives (4 KB of a 6 x 1024^2 input: about
// 6000 samples per cell). So on a full-sphere target the walk goes through the input in
// kTile x kTile blocks of one face: when a block's four corner samples and its centre lie in
// one cell, the whole block is given to that cell without further cell() calls; otherwise it
// is split in four, down to 2 x 2 blocks, whose samples are all corners. The cost is then
// proportional to the cells' perimeter in input pixels, not to their area. Most cells are
// convex in their chart and a block is a near-affine image of a square there, so a block
// whose corners share a cell lies inside it up to a second-order bulge of its edges; the
// polar grids' pole cells are not convex (their border with the first row is scalloped by
// the interpolation weights), so a few samples there can be given to a neighbour.
// tests/grid measures how many samples the shortcut assigns differently from cell() on every
// grid model.
//
// Tiles are used only when cells hold at least kMinSamplesPerTiledCell samples on average
// (about four blocks), and only on the sphere (a hemisphere target drops pixels, so its
// samples are not whole tiles). The walk is cut into bands of kTile image rows; the result of
// a band does not depend on how bands are grouped into chunks.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "grid/grid_model.h"
#include "target/target.h"

namespace sphc {

class CellWalk {
 public:
  static constexpr int kTile = 16;
  static constexpr size_t kMinSamplesPerTiledCell = 4 * kTile * kTile;

  CellWalk(const Target& target, const GridModel& model) : target_(target), model_(model) {
    const SphericalImage& image = target.image();
    width_ = image.width();
    height_ = image.height();
    faces_ = image.geometry() == ImageGeometry::kCube ? 6 : 1;
    const bool whole = target.size() == static_cast<size_t>(faces_) * width_ * height_ && target.size() > 0;
    tiled_ = whole && target.domain() == Domain::kSphere &&
             target.size() >= kMinSamplesPerTiledCell * std::max<size_t>(model.support_count(), 1);
  }

  bool tiled() const { return tiled_; }
  // Units of work: bands of kTile image rows when tiled, else single samples.
  size_t unit_count() const {
    return tiled_ ? static_cast<size_t>(faces_) * bands_per_face() : target_.size();
  }
  size_t samples_per_unit() const { return tiled_ ? static_cast<size_t>(width_) * kTile : 1; }

  // Calls visit(cell, s) for every sample s of units [begin, end).
  template <class Visit>
  void walk(size_t begin, size_t end, Visit&& visit) const {
    if (!tiled_) {
      for (size_t s = begin; s < end; ++s) visit(model_.cell(target_.direction(s)), s);
      return;
    }
    for (size_t u = begin; u < end; ++u) {
      const int face = static_cast<int>(u / bands_per_face());
      const int j0 = static_cast<int>(u % bands_per_face()) * kTile;
      const int j1 = std::min(j0 + kTile, height_);
      for (int i0 = 0; i0 < width_; i0 += kTile) block(face, i0, std::min(i0 + kTile, width_), j0, j1, visit);
    }
  }

 private:
  // The samples [i0, i1) x [j0, j1) of one face: whole to one cell when its corners and its
  // centre share it, else split in four (a block of at most 2 x 2 is all corners).
  template <class Visit>
  void block(int face, int i0, int i1, int j0, int j1, Visit& visit) const {
    const uint32_t c = model_.cell(direction(face, i0, j0));
    const bool small = i1 - i0 <= 2 && j1 - j0 <= 2;
    const bool one_cell = c == model_.cell(direction(face, i1 - 1, j0)) &&
                          c == model_.cell(direction(face, i0, j1 - 1)) &&
                          c == model_.cell(direction(face, i1 - 1, j1 - 1)) &&
                          (small || c == model_.cell(direction(face, (i0 + i1) / 2, (j0 + j1) / 2)));
    if (one_cell) {
      for (int j = j0; j < j1; ++j) {
        for (int i = i0; i < i1; ++i) visit(c, index(face, i, j));
      }
    } else if (small) {
      for (int j = j0; j < j1; ++j) {
        for (int i = i0; i < i1; ++i) visit(model_.cell(direction(face, i, j)), index(face, i, j));
      }
    } else {
      const int im = i1 - i0 > 1 ? (i0 + i1) / 2 : i1, jm = j1 - j0 > 1 ? (j0 + j1) / 2 : j1;
      block(face, i0, im, j0, jm, visit);
      if (im < i1) block(face, im, i1, j0, jm, visit);
      if (jm < j1) block(face, i0, im, jm, j1, visit);
      if (im < i1 && jm < j1) block(face, im, i1, jm, j1, visit);
    }
  }

  size_t bands_per_face() const { return static_cast<size_t>((height_ + kTile - 1) / kTile); }
  size_t index(int face, int i, int j) const {
    return (static_cast<size_t>(face) * height_ + j) * width_ + i;
  }
  const Vec3& direction(int face, int i, int j) const { return target_.direction(index(face, i, j)); }

  const Target& target_;
  const GridModel& model_;
  int width_ = 0, height_ = 0, faces_ = 1;
  bool tiled_ = false;
};

}  // namespace sphc
