// The area fit's inner loop: every target sample with the support whose cell holds it.
//
// cell() per sample costs 3-10x the rest of a pass over the samples (atan2, sqrt, a face
// search), and the samples of one input tile mostly fall into one cell when cells are much
// larger than input pixels, which is what a byte budget gives (4 KB of a 6 x 1024^2 input: about
// 6000 samples per cell). So on a full-sphere target the walk goes through the input in
// kTile x kTile tiles of one face: when a 3 x 3 probe of the tile's samples (corners, edge
// midpoints, centre) lies in one cell, the whole tile is given to that cell without further
// cell() calls; otherwise each of its samples is looked up. Most cells are convex in their
// chart and a tile is a near-affine image of a square there, so a tile whose probe shares a
// cell lies inside it up to a second-order bulge of its edges; the polar grids' pole cells
// are not convex (their border with the first row is scalloped by the interpolation
// weights), so a few samples there can be given to a neighbour. tests/grid measures how many
// samples the shortcut assigns differently from cell() on every grid model.
//
// Tiles are used only when cells hold at least kMinSamplesPerTiledCell samples on average
// (about four tiles), and only on the sphere (a hemisphere target drops pixels, so its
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
  static constexpr int kTile = 8;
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
      for (int i0 = 0; i0 < width_; i0 += kTile) {
        const int i1 = std::min(i0 + kTile, width_);
        // The corners, the edge midpoints and the centre: a 3 x 3 probe of the tile.
        const int is[3] = {i0, (i0 + i1) / 2, i1 - 1}, js[3] = {j0, (j0 + j1) / 2, j1 - 1};
        const uint32_t c = model_.cell(direction(face, i0, j0));
        bool one_cell = true;
        for (int b = 0; b < 3 && one_cell; ++b) {
          for (int a = 0; a < 3 && one_cell; ++a) {
            if (a + b > 0) one_cell = c == model_.cell(direction(face, is[a], js[b]));
          }
        }
        for (int j = j0; j < j1; ++j) {
          for (int i = i0; i < i1; ++i) {
            const size_t s = index(face, i, j);
            visit(one_cell ? c : model_.cell(target_.direction(s)), s);
          }
        }
      }
    }
  }

 private:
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
