#include "wavelet/subband_coder.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdlib>
#include <memory>

#include "format/range_coder.h"

namespace sphc {
namespace {

using format::IntegerModel;
using format::kProbabilityHalf;

constexpr int kClasses = 2;
constexpr int kMaxLog2Size = 11;  // regions up to 2048 x 2048
constexpr int kMaxOctaves = 12;
constexpr int kBuckets = 6;

int bucket(int32_t m) { return m == 0 ? 0 : m == 1 ? 1 : m == 2 ? 2 : m <= 4 ? 3 : m <= 8 ? 4 : 5; }

struct Contexts {
  Contexts() {
    for (auto& c : region_by_parent)
      for (auto& s : c) s.fill(kProbabilityHalf);
    sign.fill(kProbabilityHalf);
  }
  // SubbandContexts::kParent: [class][log2 size][parent], one sign context per class.
  std::array<std::array<std::array<uint16_t, 2>, kMaxLog2Size + 1>, kClasses> region_by_parent;
  std::array<uint16_t, kClasses> sign;
  // kNeighbourhood: [class][log2 size][parent][left + up + up-left significant][class-0 plane
  // significant]; signs by [class][orientation, 3 = LL][signs of left and up, 3 x 3].
  std::array<std::array<std::array<std::array<std::array<format::CountingBit, 2>, 4>, 2>, kMaxLog2Size + 1>, kClasses>
      region;
  std::array<std::array<std::array<format::CountingBit, 9>, 4>, kClasses> sign_by_neighbours;
  // |q| - 1 by [class][octave + 1, 0 = LL][bucket]: IntegerModel for kParent, else counting.
  std::array<std::array<std::array<IntegerModel, kBuckets>, kMaxOctaves + 1>, kClasses> magnitude;
  std::array<std::array<std::array<format::CountingIntegerModel, kBuckets>, kMaxOctaves + 1>, kClasses> magnitude_counting;
};

// One subband of a plane: origin, side, octave (-1 for LL), orientation (0 x, 1 y, 2 both).
struct Band {
  int x0, y0, size, octave, orientation;
};

std::vector<Band> bands_coarse_to_fine(int n, int levels) {
  std::vector<Band> bands;
  const int coarse = n >> levels;
  bands.push_back({0, 0, coarse, -1, 0});
  for (int octave = levels - 1; octave >= 0; --octave) {
    const int s = n >> (octave + 1);
    bands.push_back({s, 0, s, octave, 0});
    bands.push_back({0, s, s, octave, 1});
    bands.push_back({s, s, s, octave, 2});
  }
  return bands;
}

template <class Io>
class SubbandWalk {
 public:
  SubbandWalk(Io& io, const SubbandLayout& layout, int32_t* q, std::span<const uint8_t> plane_class)
      : io_(io), n_(layout.n), levels_(layout.levels), contexts_kind_(layout.contexts), q_(q), class_(plane_class) {
    if constexpr (Io::kEncoding) build_prefix(layout.planes);
    build_pyramid(layout.planes);
  }

  void run(int planes) {
    const auto bands = bands_coarse_to_fine(n_, levels_);
    for (size_t b = 0; b < bands.size(); ++b) {
      int reference = -1;  // the chart's class-0 plane, coded before its class-1 planes
      for (int p = 0; p < planes; ++p) {
        plane_ = p;
        if (class_[p] == 0) reference = p;
        reference_ = class_[p] == 0 ? -1 : reference;
        band_ = bands[b];
        code_region(0, 0, band_.size, false);
      }
    }
  }

 private:
  int32_t& at(int x, int y) { return q_[(static_cast<size_t>(plane_) * n_ + y) * n_ + x]; }

  // Encoder only: nonzero counts as a summed-area table per plane, O(1) region queries.
  void build_prefix(int planes) {
    const size_t side = static_cast<size_t>(n_) + 1;
    prefix_.assign(static_cast<size_t>(planes) * side * side, 0);
    for (int p = 0; p < planes; ++p) {
      uint32_t* s = prefix_.data() + static_cast<size_t>(p) * side * side;
      for (int y = 0; y < n_; ++y) {
        for (int x = 0; x < n_; ++x) {
          const int32_t v = q_[(static_cast<size_t>(p) * n_ + y) * n_ + x];
          s[(y + 1) * side + x + 1] = (v != 0) + s[y * side + x + 1] + s[(y + 1) * side + x] - s[y * side + x];
        }
      }
    }
  }
  bool region_nonzero(int x, int y, int size) const {
    const size_t side = static_cast<size_t>(n_) + 1;
    const uint32_t* s = prefix_.data() + static_cast<size_t>(plane_) * side * side;
    const size_t x1 = x + size, y1 = y + size;
    return s[y1 * side + x1] - s[y * side + x1] - s[y1 * side + x] + s[y * side + x] != 0;
  }

  // The parent subband (one octave coarser, same orientation) exists for every detail band
  // but the coarsest octave's; its coordinates are half the child's, relative to the band.
  bool has_parent() const { return band_.octave >= 0 && band_.octave + 1 < levels_; }
  int parent_origin_x() const { return band_.orientation != 1 ? band_.size / 2 : 0; }
  int parent_origin_y() const { return band_.orientation != 0 ? band_.size / 2 : 0; }

  // Significance of every coded region, per plane and log2 size, at the region's absolute
  // (Mallat layout) coordinates: every subband is a square aligned to its own side, so each of
  // its quadtree regions is one cell of a level. A region never coded (inside a zero region)
  // reads 0, which is what it holds. Decoded (or, encoding, already coded) regions only: both
  // sides see the same. Memory: 1/3 of a byte per coefficient beyond the coefficients' own.
  void build_pyramid(int planes) {
    const int log2_n = std::countr_zero(static_cast<unsigned>(n_));
    level_offset_.assign(static_cast<size_t>(log2_n) + 1, 0);
    size_t per_plane = 0;
    for (int l = 0; l <= log2_n; ++l) {
      level_offset_[l] = per_plane;
      per_plane += static_cast<size_t>(n_ >> l) * (n_ >> l);
    }
    per_plane_ = per_plane;
    significance_.assign(static_cast<size_t>(planes) * per_plane, 0);
  }
  uint8_t& significance(int plane, int log2_size, int x, int y) {
    const int side = n_ >> log2_size;
    return significance_[static_cast<size_t>(plane) * per_plane_ + level_offset_[log2_size] +
                         static_cast<size_t>(y >> log2_size) * side + (x >> log2_size)];
  }

  int parent_significant(int rx, int ry, int size) {
    if (!has_parent()) return 0;
    const int ps = std::max(1, size / 2);
    return significance(plane_, std::countr_zero(static_cast<unsigned>(ps)), parent_origin_x() + rx / 2,
                        parent_origin_y() + ry / 2);
  }

  int code_region_bit(int rx, int ry, int size, int bit) {
    const int cls = class_[plane_];
    const int log2_size = std::countr_zero(static_cast<unsigned>(size));
    const int parent = parent_significant(rx, ry, size);
    if (contexts_kind_ == SubbandContexts::kParent) {
      return io_.bit(contexts_.region_by_parent[cls][std::min(kMaxLog2Size, log2_size)][parent], bit);
    }
    const int x = band_.x0 + rx, y = band_.y0 + ry;
    const int neighbours = (rx > 0 ? significance(plane_, log2_size, x - size, y) : 0) +
                           (ry > 0 ? significance(plane_, log2_size, x, y - size) : 0) +
                           (rx > 0 && ry > 0 ? significance(plane_, log2_size, x - size, y - size) : 0);
    const int reference = reference_ >= 0 ? significance(reference_, log2_size, x, y) : 0;
    return io_.bit(contexts_.region[cls][std::min(kMaxLog2Size, log2_size)][parent][neighbours][reference], bit);
  }

  int code_sign(int rx, int ry, int negative) {
    const int cls = class_[plane_];
    if (contexts_kind_ == SubbandContexts::kParent) return io_.bit(contexts_.sign[cls], negative);
    auto sign_of = [](int32_t v) { return v == 0 ? 0 : v > 0 ? 1 : 2; };
    const int left = rx > 0 ? sign_of(at(band_.x0 + rx - 1, band_.y0 + ry)) : 0;
    const int up = ry > 0 ? sign_of(at(band_.x0 + rx, band_.y0 + ry - 1)) : 0;
    return io_.bit(contexts_.sign_by_neighbours[cls][band_.octave < 0 ? 3 : band_.orientation][3 * left + up], negative);
  }

  int32_t neighbourhood(int rx, int ry) {
    int32_t m = 0;
    if (rx > 0) m += std::abs(at(band_.x0 + rx - 1, band_.y0 + ry));
    if (ry > 0) m += std::abs(at(band_.x0 + rx, band_.y0 + ry - 1));
    if (has_parent()) m += 2 * std::abs(at(parent_origin_x() + rx / 2, parent_origin_y() + ry / 2));
    return m;
  }

  // (rx, ry): region origin relative to the band.
  bool code_region(int rx, int ry, int size, bool known_nonzero) {
    const int cls = class_[plane_];
    int significant = 1;
    if (!known_nonzero) {
      significant = code_region_bit(rx, ry, size, Io::kEncoding ? region_nonzero(band_.x0 + rx, band_.y0 + ry, size) : 0);
    }
    if (!significant) return false;
    significance(plane_, std::countr_zero(static_cast<unsigned>(size)), band_.x0 + rx, band_.y0 + ry) = 1;
    if (size == 1) {
      int32_t& v = at(band_.x0 + rx, band_.y0 + ry);
      const int octave = std::min(kMaxOctaves, band_.octave + 1), b = bucket(neighbourhood(rx, ry));
      const int32_t coded = Io::kEncoding ? std::abs(v) - 1 : 0;
      const int32_t magnitude = 1 + (contexts_kind_ == SubbandContexts::kParent
                                         ? io_.integer(contexts_.magnitude[cls][octave][b], coded)
                                         : io_.integer(contexts_.magnitude_counting[cls][octave][b], coded));
      const int negative = code_sign(rx, ry, v < 0);
      if constexpr (!Io::kEncoding) v = negative ? -magnitude : magnitude;
      return true;
    }
    const int h = size / 2;
    const bool a = code_region(rx, ry, h, false);
    const bool b = code_region(rx + h, ry, h, false);
    const bool c = code_region(rx, ry + h, h, false);
    code_region(rx + h, ry + h, h, !(a || b || c));
    return true;
  }

  Io& io_;
  int n_, levels_;
  SubbandContexts contexts_kind_;
  int32_t* q_;
  std::span<const uint8_t> class_;
  std::vector<uint32_t> prefix_;
  std::vector<uint8_t> significance_;
  std::vector<size_t> level_offset_;
  size_t per_plane_ = 0;
  Contexts contexts_;
  int plane_ = 0, reference_ = -1;
  Band band_{};
};

}  // namespace

std::vector<uint8_t> encode_subbands(const SubbandLayout& layout, std::span<const int32_t> coefficients,
                                     std::span<const uint8_t> plane_class) {
  std::vector<int32_t> q(coefficients.begin(), coefficients.end());  // the walk indexes a mutable plane
  format::RangeEncoding io;
  auto walk = std::make_unique<SubbandWalk<format::RangeEncoding>>(io, layout, q.data(), plane_class);
  walk->run(layout.planes);
  return io.encoder.finish();
}

std::vector<int32_t> decode_subbands(const SubbandLayout& layout, std::span<const uint8_t> bytes,
                                     std::span<const uint8_t> plane_class, int32_t max_magnitude) {
  std::vector<int32_t> q(static_cast<size_t>(layout.planes) * layout.n * layout.n, 0);
  format::RangeDecoding io(bytes, 0, max_magnitude - 1);
  auto walk = std::make_unique<SubbandWalk<format::RangeDecoding>>(io, layout, q.data(), plane_class);
  walk->run(layout.planes);
  return q;
}

}  // namespace sphc
