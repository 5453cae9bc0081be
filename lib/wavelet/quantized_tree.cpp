#include "wavelet/quantized_tree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>

#include "core/colour.h"
#include "format/blob.h"
#include "format/quantizer.h"
#include "format/range_coder.h"

namespace sphc {
namespace {

using format::IntegerModel;
using format::kProbabilityHalf;

constexpr int kClasses = 2;
constexpr int kLevels = kMaxWaveletLevels;
constexpr int kBuckets = 6;
constexpr int kFaces = icosahedron::kFaceCount;

int bucket(int32_t m) { return m == 0 ? 0 : m == 1 ? 1 : m == 2 ? 2 : m <= 4 ? 3 : m <= 8 ? 4 : 5; }
int colour_class(int channel, int channels) { return channels == 3 && channel > 0 ? 1 : 0; }

size_t node_limit(size_t payload_bytes) { return kMaxTreeNodesFloor + kMaxTreeNodesPerByte * payload_bytes; }

struct Contexts {
  Contexts() {
    for (auto& l : subtree)
      for (auto& p : l) p.fill(kProbabilityHalf);
    for (auto& l : node) l.fill(kProbabilityHalf);
  }
  // [level][parent N][significant earlier siblings: 0, 1, 2 or more]
  std::array<std::array<std::array<uint16_t, 3>, 2>, kLevels> subtree;
  std::array<std::array<uint16_t, 2>, kLevels> node;  // [level][parent N]
  std::array<std::array<std::array<IntegerModel, kBuckets>, kLevels>, kClasses> value;
  std::array<IntegerModel, kClasses> top;
};

// The step of each level and of the top values for one step code.
struct Steps {
  Steps(const QuantizedTreeShape& shape, uint16_t code) {
    const double step = format::step_from_code(code);
    base = step;
    top = step / std::sqrt(shape.basis.top_energy);
    for (int l = 0; l < shape.levels; ++l) level[l] = step / std::sqrt(shape.basis.delta_energy[l]);
  }
  double base, top;
  std::array<double, kLevels> level{};
};

// The encoder's view of the dense tree: opponent colours, the quantity the significance test
// compares with the step, and per probe the subtree (T) and node (N) flags.
class DenseView {
 public:
  DenseView(const QuantizedTreeShape& shape, std::span<const float> top, const DenseTree& dense)
      : shape_(shape), dense_(dense), c_(shape.channels), v_(3 * shape.channels) {
    top_.resize(top.size());
    for (size_t i = 0; i < top.size() / c_; ++i) to_coding_space(&top[i * c_], &top_[i * c_]);
    const size_t nodes = dense.node_count();
    x_.resize(nodes * v_);
    subtree_max_.assign(nodes, 0.0f);
    flags_.assign(nodes, 0);
    for (int l = shape.levels - 1; l >= 0; --l) {
      const double weight = std::sqrt(shape.basis.delta_energy[l]);
      const size_t per_face = size_t{1} << (2 * l);
      for (int f = 0; f < kFaces; ++f) {
        for (size_t k = 0; k < per_face; ++k) {
          const size_t n = dense.index(f, l, k);
          float m = 0;
          for (int kk = 0; kk < 3; ++kk) to_coding_space(dense.delta(n) + kk * c_, &x_[n * v_ + kk * c_]);
          for (int i = 0; i < v_; ++i) m = std::max(m, static_cast<float>(std::fabs(x_[n * v_ + i]) * weight));
          if (l + 1 < shape.levels) {
            for (int c = 0; c < 4; ++c) m = std::max(m, subtree_max_[dense.index(f, l + 1, 4 * k + c)]);
          }
          subtree_max_[n] = m;
        }
      }
    }
  }

  // The largest |value| * sqrt(E): the coarsest useful base step is about this.
  double largest() const {
    double m = 0;
    const double weight = std::sqrt(shape_.basis.top_energy);
    for (float v : top_) m = std::max(m, std::fabs(v) * weight);
    for (int f = 0; f < kFaces; ++f) m = std::max(m, static_cast<double>(subtree_max_[dense_.index(f, 0, 0)]));
    return m;
  }

  // Sets the flags of every node the walk can reach at these steps.
  void mark(const Steps& steps) {
    steps_ = &steps;
    for (int f = 0; f < kFaces; ++f) mark(f, 0, 0);
  }

  size_t index(int face, int level, size_t k) const { return dense_.index(face, level, k); }
  bool subtree_significant(size_t n) const { return flags_[n] & 1; }
  bool node_significant(size_t n) const { return flags_[n] & 2; }
  float value(size_t n, int i) const { return x_[n * v_ + i]; }
  float top(size_t i) const { return top_[i]; }

 private:
  void to_coding_space(const float* in, float* out) const {
    if (c_ == 3) {
      double yuv[3];
      rgb_to_opponent(in[0], in[1], in[2], yuv);
      for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<float>(yuv[ch]);
    } else {
      std::copy(in, in + c_, out);
    }
  }

  // Exact (it quantizes what the walk will code), except that a subtree whose largest value is
  // below half a step is skipped: it quantizes to zero with a wide margin (the dead zone ends
  // at 0.6 steps).
  bool mark(int face, int level, size_t k) {
    const size_t n = dense_.index(face, level, k);
    if (subtree_max_[n] < 0.5 * steps_->base) {
      flags_[n] = 0;
      return false;
    }
    bool node = false;
    const double step = steps_->level[level];
    for (int i = 0; i < v_ && !node; ++i) node = format::quantize(x_[n * v_ + i], step) != 0;
    bool below = false;
    if (level + 1 < shape_.levels) {
      for (int c = 0; c < 4; ++c) below |= mark(face, level + 1, 4 * k + c);
    }
    flags_[n] = static_cast<uint8_t>((node ? 2 : 0) | (node || below ? 1 : 0));
    return node || below;
  }

  const QuantizedTreeShape& shape_;
  const DenseTree& dense_;
  int c_, v_;
  std::vector<float> top_, x_, subtree_max_;
  std::vector<uint8_t> flags_;
  const Steps* steps_ = nullptr;
};

// One walk for both directions: encoding reads flags and values from `view`, decoding builds
// `tree` and `top` (dequantized, RGB). Both count the nodes a decoder allocates.
template <class Io>
class TreeWalk {
 public:
  TreeWalk(Io& io, const QuantizedTreeShape& shape, const Steps& steps, const DenseView* view, size_t limit)
      : io_(io), shape_(shape), steps_(steps), view_(view), c_(shape.channels), v_(3 * shape.channels), limit_(limit) {}

  // Returns false when a decoded stream asks for more nodes than the limit or a value beyond
  // float range (decoding stops there).
  bool run(std::vector<float>* top, CoefficientTree* tree) {
    top_ = top;
    tree_ = tree;
    if (!code_top()) return false;
    for (int f = 0; f < kFaces; ++f) {
      const int t = io_.bit(contexts_->subtree[0][1][0], Io::kEncoding ? view_->subtree_significant(view_->index(f, 0, 0)) : 0);
      if (!t) continue;
      const uint32_t node = static_cast<uint32_t>(nodes_);
      if (!allocate(1)) return false;
      if constexpr (!Io::kEncoding) tree_->roots[f] = node;
      const std::array<int32_t, 4> none{};
      if (!code_node(f, 0, 0, 1, none, node)) return false;
    }
    return true;
  }
  size_t nodes() const { return nodes_; }

 private:
  bool allocate(size_t count) {
    nodes_ += count;
    if constexpr (!Io::kEncoding) {
      if (nodes_ > limit_) return false;
      tree_->first_child.resize(nodes_, CoefficientTree::kNone);
      tree_->deltas.resize(nodes_ * v_, 0.0f);
    }
    return true;
  }

  bool store(const double* x, float* out) const {
    double rgb[4];
    if (c_ == 3) opponent_to_rgb(x[0], x[1], x[2], rgb);
    else std::copy(x, x + c_, rgb);
    for (int ch = 0; ch < c_; ++ch) {
      out[ch] = static_cast<float>(rgb[ch]);
      if (!std::isfinite(out[ch])) return false;
    }
    return true;
  }

  bool code_top() {
    for (int i = 0; i < shape_.basis.top_count; ++i) {
      double x[4];
      for (int ch = 0; ch < c_; ++ch) {
        IntegerModel& m = contexts_->top[colour_class(ch, c_)];
        const int32_t q = io_.integer(m, Io::kEncoding ? format::quantize(view_->top(i * c_ + ch), steps_.top) : 0);
        x[ch] = q * steps_.top;
      }
      if constexpr (!Io::kEncoding) {
        if (!store(x, top_->data() + i * c_)) return false;
      }
    }
    return true;
  }

  // The node (face, level, k), whose subtree bit was 1, at index `node` of the sparse tree.
  bool code_node(int face, int level, size_t k, int parent_node_bit, const std::array<int32_t, 4>& parent_sum,
                 uint32_t node) {
    const size_t n = Io::kEncoding ? view_->index(face, level, k) : 0;
    const bool has_children = level + 1 < shape_.levels;
    int node_bit = 1;
    if (has_children) {
      node_bit = io_.bit(contexts_->node[level][parent_node_bit], Io::kEncoding ? view_->node_significant(n) : 0);
    }
    std::array<int32_t, 4> sum{};
    if (node_bit) {
      const double step = steps_.level[level];
      for (int kk = 0; kk < 3; ++kk) {
        double x[4];
        for (int ch = 0; ch < c_; ++ch) {
          IntegerModel& m = contexts_->value[colour_class(ch, c_)][level][bucket(parent_sum[ch])];
          const int32_t q = io_.integer(m, Io::kEncoding ? format::quantize(view_->value(n, kk * c_ + ch), step) : 0);
          sum[ch] += std::abs(q);
          x[ch] = q * step;
        }
        if constexpr (!Io::kEncoding) {
          if (!store(x, tree_->deltas.data() + static_cast<size_t>(node) * v_ + kk * c_)) return false;
        }
      }
    }
    if (!has_children) return true;
    std::array<int, 4> t{};
    int significant = 0;
    for (int c = 0; c < 4; ++c) {
      if (c == 3 && !node_bit && significant == 0) {
        t[c] = 1;  // the subtree is significant, the node is not: some child must be
      } else {
        const size_t child = Io::kEncoding ? view_->index(face, level + 1, 4 * k + c) : 0;
        t[c] = io_.bit(contexts_->subtree[level + 1][node_bit][std::min(significant, 2)],
                       Io::kEncoding ? view_->subtree_significant(child) : 0);
      }
      significant += t[c];
    }
    if (significant == 0) return true;
    const uint32_t first = static_cast<uint32_t>(nodes_);
    if (!allocate(4)) return false;
    if constexpr (!Io::kEncoding) tree_->first_child[node] = first;
    for (int c = 0; c < 4; ++c) {
      if (t[c] && !code_node(face, level + 1, 4 * k + c, node_bit, sum, first + c)) return false;
    }
    return true;
  }

  Io& io_;
  const QuantizedTreeShape& shape_;
  const Steps& steps_;
  const DenseView* view_;
  int c_, v_;
  size_t limit_;
  size_t nodes_ = 0;
  std::unique_ptr<Contexts> contexts_ = std::make_unique<Contexts>();
  std::vector<float>* top_ = nullptr;
  CoefficientTree* tree_ = nullptr;
};

Status check_shape(const QuantizedTreeShape& shape) {
  if (shape.levels < 1 || shape.levels > kLevels || shape.channels < 1 || shape.channels > 4 ||
      static_cast<int>(shape.basis.delta_energy.size()) < shape.levels || shape.basis.top_count < 1) {
    return Status::Invalid("quantized wavelet tree: bad shape");
  }
  return Status::Ok();
}

}  // namespace

Result<QuantizedTreeCode> encode_quantized_tree(const QuantizedTreeShape& shape, std::span<const float> top,
                                                const DenseTree& dense, size_t budget,
                                                const std::function<size_t(size_t)>& blob_bytes) {
  SPHC_RETURN_IF_ERROR(check_shape(shape));
  if (dense.levels() != shape.levels || dense.values_per_node() != 3 * shape.channels ||
      top.size() != static_cast<size_t>(shape.basis.top_count) * shape.channels) {
    return Status::Invalid("quantized wavelet tree: the analysis does not match the shape");
  }
  DenseView view(shape, top, dense);
  // Bytes, or nothing when the tree would need more nodes than a decoder accepts.
  auto code_at = [&](uint16_t code) -> std::optional<std::vector<uint8_t>> {
    const Steps steps(shape, code);
    view.mark(steps);
    format::RangeEncoding io;
    TreeWalk<format::RangeEncoding> walk(io, shape, steps, &view, 0);
    walk.run(nullptr, nullptr);
    std::vector<uint8_t> bytes = io.encoder.finish();
    if (walk.nodes() > node_limit(2 + bytes.size())) return std::nullopt;
    return bytes;
  };
  auto size_at = [&](uint16_t code) {
    const auto bytes = code_at(code);
    return bytes ? blob_bytes(2 + bytes->size()) : SIZE_MAX;
  };
  const double largest = std::max(view.largest(), 1e-30);
  // Steps from the finest that cannot clamp (|q| < 2^23) to the coarsest that keeps the
  // largest value.
  const uint16_t finest = static_cast<uint16_t>(std::min(65535, format::code_at_most(largest / (1 << 23)) + 1));
  const uint16_t coarsest = std::max(finest, format::code_at_most(largest / (1 - format::kDeadZoneRounding)));
  uint16_t code = 0;
  if (budget != 0) {
    const auto fitting = format::finest_code_within(finest, coarsest, budget, size_at);
    if (!fitting) {
      return Status::Invalid("the budget of " + std::to_string(budget) +
                             " bytes does not hold even the coarsest quantized tree");
    }
    code = *fitting;
  } else {
    // No budget: about 12 bits below the largest value, close to the float fit.
    code = static_cast<uint16_t>(std::max(static_cast<int>(finest), static_cast<int>(coarsest) - 12 * 256));
    while (code < coarsest && size_at(code) == SIZE_MAX) code = static_cast<uint16_t>(std::min<int>(coarsest, code + 256));
  }
  auto bytes = code_at(code);
  if (!bytes) return Status::Invalid("quantized wavelet tree: no step within the decoder's node bound");
  QuantizedTreeCode out;
  out.step_code = code;
  out.bytes = std::move(*bytes);
  return out;
}

Status decode_quantized_tree(const QuantizedTreeShape& shape, const QuantizedTreeCode& code, size_t payload_bytes,
                             std::vector<float>& top, CoefficientTree& tree) {
  SPHC_RETURN_IF_ERROR(check_shape(shape));
  top.assign(static_cast<size_t>(shape.basis.top_count) * shape.channels, 0.0f);
  tree = CoefficientTree();
  tree.values_per_node = 3 * shape.channels;
  const Steps steps(shape, code.step_code);
  format::RangeDecoding io(code.bytes, -format::kMaxQuantized, format::kMaxQuantized);
  const size_t limit = node_limit(payload_bytes);
  TreeWalk<format::RangeDecoding> walk(io, shape, steps, nullptr, limit);
  if (!walk.run(&top, &tree)) {
    if (walk.nodes() > limit) {
      return Status::Corrupt("quantized wavelet tree: the stream asks for more than " + std::to_string(limit) +
                             " nodes in a payload of " + std::to_string(payload_bytes) + " bytes (at most " +
                             std::to_string(kMaxTreeNodesPerByte) + " per byte)");
    }
    return Status::Corrupt("quantized wavelet tree: a value is beyond float range");
  }
  return Status::Ok();
}

Status quantize_tree_within(const QuantizedTreeShape& shape, const DenseTree& dense, size_t config_bytes,
                            size_t budget, std::vector<float>& top, CoefficientTree& tree, QuantizedTreeCode& code,
                            std::string& note) {
  auto coded = encode_quantized_tree(shape, top, dense, budget,
                                     [&](size_t payload) { return format::blob_size(config_bytes, payload); });
  if (!coded.ok()) return coded.status();
  code = std::move(coded.value());
  SPHC_RETURN_IF_ERROR(decode_quantized_tree(shape, code, 2 + code.bytes.size(), top, tree));
  note = "levels " + std::to_string(shape.levels) + ", step " + std::to_string(format::step_from_code(code.step_code)) +
         ", " + std::to_string(tree.node_count()) + " of " + std::to_string(dense.node_count()) +
         " nodes on the paths to nonzero values";
  return Status::Ok();
}

}  // namespace sphc
