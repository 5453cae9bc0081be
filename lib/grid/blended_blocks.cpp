#include "grid/blended_blocks.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "grid/block_poly.h"
#include "grid/least_squares.h"

namespace sphc {
namespace {

BlockPoly<2> one_minus(const BlockPoly<2>& x) {
  BlockPoly<2> r;
  r.c[0][0] = 1 - x.c[0][0];
  r.c[1][0] = -x.c[1][0];
  r.c[0][1] = -x.c[0][1];
  r.c[1][1] = -x.c[1][1];
  return r;
}

// What a block interpolates: the blend, then both points' local coordinates.
constexpr int kQuantities = 5;
void quantities_of(const BlendedLocalPoint& p, double* q) {
  q[0] = p.blend;
  q[1] = p.first.fx;
  q[2] = p.first.fy;
  q[3] = p.second.fx;
  q[4] = p.second.fy;
}

// The basis functions at a sample: chart weight times (1 - fx or fx) times (1 - fy or fy), for
// the quantities q (blend, then both points' local coordinates).
void basis_at(const double* q, double* g) {
  for (int h = 0; h < 2; ++h) {
    const double weight = h == 0 ? q[0] : 1 - q[0], fx = q[1 + 2 * h], fy = q[2 + 2 * h];
    const double x[2] = {weight * (1 - fx), weight * fx}, y[2] = {1 - fy, fy};
    for (int k = 0; k < 4; ++k) g[4 * h + k] = x[k & 1] * y[k >> 1];
  }
}

}  // namespace

struct BlendedBlocks::Interpolation {
  BlockPoly<2> quantity[kQuantities];
  // A sample's block coordinates (a, b) in [0, 1]: (i - i0) / da, (j - j0) / db (0 where the
  // block is one sample wide or tall).
  int i0, j0;
  double da, db;
  double a(int i) const { return da > 0 ? (i - i0) / da : 0; }
  double b(int j) const { return db > 0 ? (j - j0) / db : 0; }
};

size_t BlendedBlocks::PieceHash::operator()(const Piece& p) const {
  size_t h = static_cast<size_t>(p.piece);
  for (const LocalPoint::Patch* patch : {&p.first, &p.second}) {
    for (int v : {patch->chart, patch->i, patch->j}) h = h * 0x9E3779B97F4A7C15ull + static_cast<size_t>(v);
  }
  return h ^ (h >> 29);
}

BlendedBlocks::BlendedBlocks(const Target& target, const GridModel& model, const InputTiles& tiles,
                             int max_samples_one_by_one)
    : target_(target), model_(model), tiles_(tiles), channels_(model.channels()),
      max_samples_one_by_one_(max_samples_one_by_one), moments_(16 * static_cast<size_t>(channels_)),
      row_moments_(4 * static_cast<size_t>(channels_)) {}

bool BlendedBlocks::at(int i, int j, BlendedLocalPoint* p) {
  const Entry& e = lattice_.at(i, j, [&](int face, int pi, int pj) {
    Entry computed;
    computed.blended = model_.blended_local_point(tiles_.direction(face, pi, pj), &computed.point);
    return computed;
  });
  *p = e.point;
  return e.blended;
}

InputTiles::Split BlendedBlocks::add_block(const InputTiles::Block& b) {
  using Split = InputTiles::Split;
  lattice_.enter(b);
  // Corners as least_squares.cpp's patch blocks take them: the first pixel and the first pixel
  // past the block (the face's last pixel at its edge), one column where the block is one wide.
  const int e_i = b.i1 - b.i0 > 1 ? std::min(b.i1, tiles_.width() - 1) : b.i0;
  const int e_j = b.j1 - b.j0 > 1 ? std::min(b.j1, tiles_.height() - 1) : b.j0;
  const int ci[4] = {b.i0, e_i, b.i0, e_i}, cj[4] = {b.j0, b.j0, e_j, e_j};
  BlendedLocalPoint corner[4];
  bool blended[4];
  for (int k = 0; k < 4; ++k) blended[k] = at(ci[k], cj[k], &corner[k]);
  const auto piece_of = [](const BlendedLocalPoint& p) { return Piece{p.first.patch, p.second.patch, p.piece}; };
  const auto same = [&](int k, int l) {
    return blended[k] == blended[l] && (!blended[k] || piece_of(corner[k]) == piece_of(corner[l]));
  };
  if (!blended[0] || !same(0, 1) || !same(0, 2) || !same(0, 3)) {
    if (!blended[0] && !blended[1] && !blended[2] && !blended[3]) return Split::kBoth;
    const bool across_i = same(0, 2) && same(1, 3), across_j = same(0, 1) && same(2, 3);
    return across_i ? Split::kColumns : across_j ? Split::kRows : Split::kBoth;
  }
  const Piece piece = piece_of(corner[0]);
  double at_corner[4][kQuantities];
  for (int k = 0; k < 4; ++k) quantities_of(corner[k], at_corner[k]);
  Interpolation f{{}, b.i0, b.j0, static_cast<double>(e_i - b.i0), static_cast<double>(e_j - b.j0)};
  for (int n = 0; n < kQuantities; ++n) {
    f.quantity[n] = bilinear(at_corner[0][n], at_corner[1][n], at_corner[2][n], at_corner[3][n]);
  }
  // The error of the interpolation at the centre and the first row's midpoint bounds it over the
  // block (least_squares.cpp's patch blocks say why). Unlike a patch block's, it is checked on the
  // smallest blocks too: the band holds the corners of the elliptic square, where the inverse
  // mapping's derivatives grow without bound, and a 2 x 2 block there can exceed the bound (on
  // ldr/irrlicht at 16 KB, the lambert/elliptic corner texels moved by 3e-3 of the range).
  const int mi[2] = {b.centre_i(), b.centre_i()}, mj[2] = {b.centre_j(), b.j0};
  double error[2][kQuantities];
  for (int k = 0; k < 2; ++k) {
    BlendedLocalPoint p;
    if (!at(mi[k], mj[k], &p) || !(piece_of(p) == piece)) return Split::kBoth;
    double v[kQuantities];
    quantities_of(p, v);
    for (int n = 0; n < kQuantities; ++n) error[k][n] = f.quantity[n].at(f.a(mi[k]), f.b(mj[k])) - v[n];
  }
  for (int n = 0; n < kQuantities; ++n) {
    const double e = std::max({std::abs(error[0][n]), std::abs(error[1][n]), std::abs(error[0][n] - error[1][n])});
    if (!(e <= kMaxLocalError)) return Split::kBoth;
  }
  PieceSums& sums = sums_of(piece);
  if ((b.i1 - b.i0) * (b.j1 - b.j0) <= max_samples_one_by_one_) {
    add_sample_by_sample(b, f, sums);
  } else {
    add_closed_form(b, f, sums);
  }
  return Split::kNone;
}

void BlendedBlocks::add_sample_by_sample(const InputTiles::Block& b, const Interpolation& f, PieceSums& sums) const {
  const int c = channels_;
  for (int j = b.j0; j < b.j1; ++j) {
    const float* v = target_.value(tiles_.index(b.face, b.i0, j));
    const double bj = f.b(j);
    for (int i = b.i0; i < b.i1; ++i, v += c) {
      double q[kQuantities], g[kBasis];
      for (int n = 0; n < kQuantities; ++n) q[n] = f.quantity[n].at(f.a(i), bj);
      basis_at(q, g);
      for (int m = 0; m < kBasis; ++m) {
        for (int l = m; l < kBasis; ++l) sums.gram[m][l] += g[m] * g[l];
        for (int ch = 0; ch < c; ++ch) sums.value[m * c + ch] += g[m] * v[ch];
      }
    }
  }
}

void BlendedBlocks::add_closed_form(const InputTiles::Block& b, const Interpolation& f, PieceSums& sums) {
  // The basis functions as polynomials of degree 3 in a and in b.
  BlockPoly<4> basis[kBasis];
  for (int h = 0; h < 2; ++h) {
    const BlockPoly<2> weight = h == 0 ? f.quantity[0] : one_minus(f.quantity[0]);
    const BlockPoly<2>& fx = f.quantity[1 + 2 * h];
    const BlockPoly<2>& fy = f.quantity[2 + 2 * h];
    const BlockPoly<3> x[2] = {weight * one_minus(fx), weight * fx};
    const BlockPoly<2> y[2] = {one_minus(fy), fy};
    for (int k = 0; k < 4; ++k) basis[4 * h + k] = x[k & 1] * y[k >> 1];
  }
  // Power sums of the pixel coordinates, to the degree of a product of two basis functions.
  double sa[7] = {}, sb[7] = {};
  for (int i = b.i0; i < b.i1; ++i) {
    const double a = f.a(i);
    double power = 1;
    for (int p = 0; p < 7; ++p, power *= a) sa[p] += power;
  }
  for (int j = b.j0; j < b.j1; ++j) {
    const double bj = f.b(j);
    double power = 1;
    for (int q = 0; q < 7; ++q, power *= bj) sb[q] += power;
  }
  add_value_moments(b, f);
  const int c = channels_;
  for (int m = 0; m < kBasis; ++m) {
    // The sum of x y over the block is sum_{r,s} y[r][s] h[r][s], h[r][s] = sum_{p,q} x[p][q]
    // sa[p + r] sb[q + s], for x the basis function m.
    double partial[4][4] = {}, h[4][4] = {};
    for (int p = 0; p < 4; ++p) {
      for (int s = 0; s < 4; ++s) {
        for (int q = 0; q < 4; ++q) partial[p][s] += basis[m].c[p][q] * sb[q + s];
      }
    }
    for (int r = 0; r < 4; ++r) {
      for (int s = 0; s < 4; ++s) {
        for (int p = 0; p < 4; ++p) h[r][s] += sa[p + r] * partial[p][s];
      }
    }
    for (int l = m; l < kBasis; ++l) {
      double sum = 0;
      for (int r = 0; r < 4; ++r) {
        for (int s = 0; s < 4; ++s) sum += h[r][s] * basis[l].c[r][s];
      }
      sums.gram[m][l] += sum;
    }
    for (int ch = 0; ch < c; ++ch) {
      double sum = 0;
      for (int p = 0; p < 4; ++p) {
        for (int q = 0; q < 4; ++q) sum += basis[m].c[p][q] * moments_[(4 * p + q) * c + ch];
      }
      sums.value[m * c + ch] += sum;
    }
  }
}

void BlendedBlocks::add_value_moments(const InputTiles::Block& b, const Interpolation& f) {
  const int c = channels_;
  double a_powers[InputTiles::kTile][4];
  for (int i = b.i0; i < b.i1; ++i) {
    a_powers[i - b.i0][0] = 1;
    for (int p = 1; p < 4; ++p) a_powers[i - b.i0][p] = a_powers[i - b.i0][p - 1] * f.a(i);
  }
  std::fill(moments_.begin(), moments_.end(), 0.0);
  for (int j = b.j0; j < b.j1; ++j) {
    const double bj = f.b(j);
    const double b_powers[4] = {1, bj, bj * bj, bj * bj * bj};
    const float* v = target_.value(tiles_.index(b.face, b.i0, j));
    const int n = b.i1 - b.i0;
    switch (c) {
      case 1: add_row_moments<1>(v, n, a_powers, b_powers, 1); break;
      case 3: add_row_moments<3>(v, n, a_powers, b_powers, 3); break;
      case 4: add_row_moments<4>(v, n, a_powers, b_powers, 4); break;
      default: add_row_moments<0>(v, n, a_powers, b_powers, c); break;
    }
  }
}

// One row of n samples at row coordinate powers b_powers: its moments sum_k a_k^p v_k, then
// weighted by b^q into moments_. C = c lets the row's sums live in registers; C = 0: any c.
template <int C>
void BlendedBlocks::add_row_moments(const float* v, int n, const double (*a_powers)[4], const double* b_powers,
                                    int c) {
  double* r = row_moments_.data();
  if constexpr (C == 0) {
    std::fill(r, r + 4 * c, 0.0);
    for (int k = 0; k < n; ++k, v += c) {
      for (int p = 0; p < 4; ++p) {
        for (int ch = 0; ch < c; ++ch) r[p * c + ch] += a_powers[k][p] * v[ch];
      }
    }
  } else {
    double sums[4][C] = {};
    for (int k = 0; k < n; ++k, v += C) {
      for (int ch = 0; ch < C; ++ch) {
        const double x = v[ch];
        for (int p = 0; p < 4; ++p) sums[p][ch] += a_powers[k][p] * x;
      }
    }
    for (int p = 0; p < 4; ++p) {
      for (int ch = 0; ch < C; ++ch) r[p * C + ch] = sums[p][ch];
    }
  }
  const int cc = C > 0 ? C : c;
  for (int p = 0; p < 4; ++p) {
    for (int q = 0; q < 4; ++q) {
      for (int ch = 0; ch < cc; ++ch) moments_[(4 * p + q) * cc + ch] += b_powers[q] * r[p * cc + ch];
    }
  }
}

BlendedBlocks::PieceSums& BlendedBlocks::sums_of(const Piece& piece) {
  if (last_ < pieces_.size() && pieces_[last_].piece == piece) return pieces_[last_];
  const auto [it, added] = piece_index_.try_emplace(piece, pieces_.size());
  if (added) {
    pieces_.push_back({piece, {}, std::vector<double>(static_cast<size_t>(kBasis) * channels_, 0.0)});
  }
  last_ = it->second;
  return pieces_[last_];
}

void BlendedBlocks::finish(const DenseBlock& add) const {
  const int c = channels_;
  std::vector<double> rhs(static_cast<size_t>(kMaxTaps) * c);
  for (const PieceSums& sums : pieces_) {
    // w[m][k]: the weight of tap k at basis function m's unit corner (0 for the other patch's taps).
    double w[kBasis][kMaxTaps] = {};
    uint32_t index[kMaxTaps];
    int n = 0;
    for (int h = 0; h < 2; ++h) {
      const LocalPoint::Patch& patch = h == 0 ? sums.piece.first : sums.piece.second;
      Tap corner[4][kMaxTaps];
      int count = 0;
      for (int k = 0; k < 4; ++k) {
        const int found = model_.local_taps({patch, static_cast<double>(k & 1), static_cast<double>(k >> 1)}, corner[k]);
        assert(k == 0 || found == count);
        count = found;
      }
      assert(n + count <= kMaxTaps);
      for (int t = 0; t < count; ++t) {
        index[n + t] = corner[0][t].index;
        for (int k = 0; k < 4; ++k) {
          assert(corner[k][t].index == index[n + t]);
          w[4 * h + k][n + t] = corner[k][t].weight;
        }
      }
      n += count;
    }
    // products = w^T G w, G symmetric (its upper triangle kept).
    double gw[kBasis][kMaxTaps] = {};
    for (int m = 0; m < kBasis; ++m) {
      for (int l = 0; l < kBasis; ++l) {
        const double g = m <= l ? sums.gram[m][l] : sums.gram[l][m];
        for (int t = 0; t < n; ++t) gw[m][t] += g * w[l][t];
      }
    }
    double products[kMaxTaps * kMaxTaps];
    for (int s = 0; s < n; ++s) {
      for (int t = s; t < n; ++t) {
        double sum = 0;
        for (int m = 0; m < kBasis; ++m) sum += w[m][s] * gw[m][t];
        products[s * kMaxTaps + t] = products[t * kMaxTaps + s] = sum;
      }
      for (int ch = 0; ch < c; ++ch) {
        double sum = 0;
        for (int m = 0; m < kBasis; ++m) sum += w[m][s] * sums.value[m * c + ch];
        rhs[s * c + ch] = sum;
      }
    }
    add(index, n, products, rhs.data());
  }
}

}  // namespace sphc
