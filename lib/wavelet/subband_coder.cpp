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
    for (auto& c : region)
      for (auto& s : c) s.fill(kProbabilityHalf);
    sign.fill(kProbabilityHalf);
  }
  std::array<std::array<std::array<uint16_t, 2>, kMaxLog2Size + 1>, kClasses> region;
  // [class][octave + 1, 0 = LL][bucket]
  std::array<std::array<std::array<IntegerModel, kBuckets>, kMaxOctaves + 1>, kClasses> magnitude;
  std::array<uint16_t, kClasses> sign;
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
      : io_(io), n_(layout.n), levels_(layout.levels), q_(q), class_(plane_class) {
    if constexpr (Io::kEncoding) build_prefix(layout.planes);
  }

  void run(int planes) {
    const auto bands = bands_coarse_to_fine(n_, levels_);
    for (size_t b = 0; b < bands.size(); ++b) {
      for (int p = 0; p < planes; ++p) {
        plane_ = p;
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

  // Decoded (or, encoding, already coded) values only: both sides see the same.
  int parent_significant(int rx, int ry, int size) {
    if (!has_parent()) return 0;
    const int px = parent_origin_x() + rx / 2, py = parent_origin_y() + ry / 2, ps = std::max(1, size / 2);
    for (int y = py; y < py + ps; ++y) {
      for (int x = px; x < px + ps; ++x) {
        if (at(x, y) != 0) return 1;
      }
    }
    return 0;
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
      const int log2_size = std::min(kMaxLog2Size, std::countr_zero(static_cast<unsigned>(size)));
      uint16_t& p = contexts_.region[cls][log2_size][parent_significant(rx, ry, size)];
      significant = io_.bit(p, Io::kEncoding ? region_nonzero(band_.x0 + rx, band_.y0 + ry, size) : 0);
    }
    if (!significant) return false;
    if (size == 1) {
      int32_t& v = at(band_.x0 + rx, band_.y0 + ry);
      IntegerModel& m = contexts_.magnitude[cls][std::min(kMaxOctaves, band_.octave + 1)][bucket(neighbourhood(rx, ry))];
      const int32_t magnitude = io_.integer(m, Io::kEncoding ? std::abs(v) - 1 : 0) + 1;
      const int negative = io_.bit(contexts_.sign[cls], v < 0);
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
  int32_t* q_;
  std::span<const uint8_t> class_;
  std::vector<uint32_t> prefix_;
  Contexts contexts_;
  int plane_ = 0;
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
