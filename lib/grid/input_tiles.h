// The input of a grid fit in square blocks of one image face, for the fits whose per-sample
// work is decided by something constant over large regions of the sphere (the cell of the
// area fit, the interpolation patch of the least-squares fit; grid/cell_walk.h,
// grid/least_squares.cpp).
//
// Computing that region per sample means the inverse mapping per sample, which costs 3-10x the
// rest of a pass over the samples (atan2, sqrt, a face search); but when regions are much
// larger than input pixels, which is what a byte budget gives (4 KB of a 6 x 1024^2 input:
// about 6000 samples per cell), the samples of one input tile mostly fall into one region. So
// the walk goes through the input in kTile x kTile blocks of one face and offers each block to
// the fit (take), which looks at a few of its samples (its corners and centre) and either
// handles the whole block at once or refuses it; a refused block is split in two (across the
// direction in which its region changes, when take() knows it) or in four, down to 2 x 2 blocks, whose samples, if refused too, go to the fit one by one (single). The cost is
// then proportional to the regions' perimeter in input pixels, not to their area.
//
// Tiles are used only when regions hold at least kMinSamplesPerTiledRegion samples on average
// (about four blocks), and only on the sphere (a hemisphere target drops pixels, so its
// samples are not whole tiles); otherwise every sample goes to single(). The walk is cut into
// units, bands of kTile image rows; what a band gives does not depend on how bands are
// grouped into chunks.
#pragma once

#include <algorithm>
#include <cstddef>

#include "target/target.h"

namespace sphc {

class InputTiles {
 public:
  static constexpr int kTile = 16;
  static constexpr size_t kMinSamplesPerTiledRegion = 4 * kTile * kTile;

  // What take() does with a block: takes it whole (kNone), or refuses it and has it split
  // across its columns (into a left and a right half), across its rows, or both (quarters).
  enum class Split { kNone, kColumns, kRows, kBoth };

  // A block of samples [i0, i1) x [j0, j1) of one face.
  struct Block {
    int face, i0, i1, j0, j1;
    // At most 2 x 2: every sample is a corner.
    bool small() const { return i1 - i0 <= 2 && j1 - j0 <= 2; }
    int centre_i() const { return (i0 + i1) / 2; }
    int centre_j() const { return (j0 + j1) / 2; }
  };

  // Tiled when `tile` and the target allows it (above).
  InputTiles(const Target& target, size_t region_count, bool tile = true) : target_(target) {
    const SphericalImage& image = target.image();
    width_ = image.width();
    height_ = image.height();
    faces_ = image.geometry() == ImageGeometry::kCube ? 6 : 1;
    const bool whole = target.size() == static_cast<size_t>(faces_) * width_ * height_ && target.size() > 0;
    tiled_ = tile && whole && target.domain() == Domain::kSphere &&
             target.size() >= kMinSamplesPerTiledRegion * std::max<size_t>(region_count, 1);
  }

  bool tiled() const { return tiled_; }
  // Units of work: bands of kTile image rows when tiled, else single samples.
  size_t unit_count() const { return tiled_ ? static_cast<size_t>(faces_) * bands_per_face() : target_.size(); }
  size_t samples_per_unit() const { return tiled_ ? static_cast<size_t>(width_) * kTile : 1; }

  // Offers the blocks of units [begin, end) to take(block) -> bool, splitting the refused ones,
  // and calls single(s) for every sample s of a refused block of at most 2 x 2 (for every
  // sample when not tiled).
  template <class Take, class Single>
  void walk(size_t begin, size_t end, Take&& take, Single&& single) const {
    if (!tiled_) {
      for (size_t s = begin; s < end; ++s) single(s);
      return;
    }
    for (size_t u = begin; u < end; ++u) {
      const int face = static_cast<int>(u / bands_per_face());
      const int j0 = static_cast<int>(u % bands_per_face()) * kTile;
      const int j1 = std::min(j0 + kTile, height_);
      for (int i0 = 0; i0 < width_; i0 += kTile) offer({face, i0, std::min(i0 + kTile, width_), j0, j1}, take, single);
    }
  }

  int width() const { return width_; }
  int height() const { return height_; }
  size_t index(int face, int i, int j) const { return (static_cast<size_t>(face) * height_ + j) * width_ + i; }
  // Computed, not read from the target's array: the walk asks for few, far-apart directions.
  Vec3 direction(int face, int i, int j) const { return target_.pixel_direction(face, i, j); }

 private:
  template <class Take, class Single>
  void offer(const Block& b, Take& take, Single& single) const {
    const Split split = take(b);
    if (split == Split::kNone) return;
    if (b.small()) {
      for (int j = b.j0; j < b.j1; ++j) {
        for (int i = b.i0; i < b.i1; ++i) single(index(b.face, i, j));
      }
      return;
    }
    // A block one sample wide (or tall) is split the other way.
    const bool wide = b.i1 - b.i0 > 1, tall = b.j1 - b.j0 > 1;
    bool split_i = wide && split != Split::kRows, split_j = tall && split != Split::kColumns;
    if (!split_i && !split_j) split_i = wide, split_j = tall;
    const int im = split_i ? b.centre_i() : b.i1, jm = split_j ? b.centre_j() : b.j1;
    offer({b.face, b.i0, im, b.j0, jm}, take, single);
    if (im < b.i1) offer({b.face, im, b.i1, b.j0, jm}, take, single);
    if (jm < b.j1) offer({b.face, b.i0, im, jm, b.j1}, take, single);
    if (im < b.i1 && jm < b.j1) offer({b.face, im, b.i1, jm, b.j1}, take, single);
  }

  size_t bands_per_face() const { return static_cast<size_t>((height_ + kTile - 1) / kTile); }

  const Target& target_;
  int width_ = 0, height_ = 0, faces_ = 1;
  bool tiled_ = false;
};

}  // namespace sphc
