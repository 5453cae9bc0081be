// The adaptive coefficient quad-tree shared by `haar` and `wavelet-linear` (survey Sec. 3.8):
// each primary face may point to a root node; each node stores three deltas per channel and
// the index of its first child; the four children of a node are consecutive (Listing 8 reads
// nodes[node.idx + c]).
//
// Payload encoding of the tree (after the model's top-level values; SPEC.md, "### haar"):
//   20 x varint   root of face f: 0 = none, else node index + 1
//   varint        node count N
//   N records     varint first child (0 = leaf, else index + 1), then 3 * channels values
// A decoder refuses: roots or children out of range, a child block that does not lie strictly
// after its parent (the only way to write a cycle or a back reference), a node referenced
// twice (shared subtrees) or never (orphans), and trees deeper than the model's level count.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/status.h"
#include "format/bytes.h"
#include "format/model_kind.h"
#include "wavelet/icosahedron.h"

namespace sphc {

// Deepest split level a blob may announce: cells of level 12 are ~1e-7 sr, far below any input.
inline constexpr int kMaxWaveletLevels = 12;

struct CoefficientTree {
  static constexpr uint32_t kNone = UINT32_MAX;
  int values_per_node = 0;  // 3 * channels
  std::array<uint32_t, icosahedron::kFaceCount> roots;
  std::vector<uint32_t> first_child;  // per node, kNone for a leaf
  std::vector<float> deltas;          // node-major, values_per_node per node

  CoefficientTree() { roots.fill(kNone); }
  size_t node_count() const { return first_child.size(); }
  const float* delta(uint32_t node) const { return deltas.data() + static_cast<size_t>(node) * values_per_node; }

  void write(format::ByteWriter& w, format::Precision precision) const;
  // Rounds the deltas to what `precision` stores, so that a fitted model equals its blob.
  void round_to(format::Precision precision);
  // Reads and validates; `max_depth` is the number of split levels (a root has depth 0).
  Status read(format::ByteReader& r, format::Precision precision, int values_per_node, int max_depth);
};

// The complete tree of an analysis: every node of levels 0..levels-1 of every face, dense.
// Node (face, level, k) has children (face, level + 1, 4k + c).
class DenseTree {
 public:
  DenseTree(int levels, int values_per_node);
  int levels() const { return levels_; }
  int values_per_node() const { return values_per_node_; }
  size_t index(int face, int level, size_t k) const {
    return offset_[level] + static_cast<size_t>(face) * (size_t{1} << (2 * level)) + k;
  }
  size_t node_count() const { return offset_[levels_]; }
  float* delta(size_t node) { return deltas_.data() + node * values_per_node_; }
  const float* delta(size_t node) const { return deltas_.data() + node * values_per_node_; }
  // The squared L2 error the node's deltas remove (exact for Haar, estimated for linear).
  double& gain(size_t node) { return gains_[node]; }
  double gain(size_t node) const { return gains_[node]; }

  // The sparse tree that keeps everything (for budget 0: perfect reconstruction).
  CoefficientTree keep_all() const;
  // The best tree whose payload (tree bytes plus `fixed_bytes`) fits `budget_bytes`, by
  // rate-distortion pruning: for a multiplier mu, a node's value is its gain minus mu times
  // its bytes plus its children block's value when positive; mu is bisected to the smallest
  // value that fits. Keeping a child block costs its four nodes, so index overhead and the
  // siblings a refinement forces are paid for honestly. Deterministic.
  // `blob_bytes(tree_bytes)` is the whole blob's size for a tree of that many bytes.
  CoefficientTree prune_to_budget(size_t budget_bytes, const std::function<size_t(size_t)>& blob_bytes,
                                  format::Precision precision) const;

 private:
  struct Plan;
  Plan plan(double mu, double node_bytes) const;
  void layout(Plan& plan, double value_bytes) const;
  void fill_greedily(Plan& plan, double value_bytes, const std::function<bool(const Plan&)>& fits) const;
  int level_of_node(size_t node) const;
  CoefficientTree materialize(const Plan& plan) const;
  int levels_, values_per_node_;
  std::vector<size_t> offset_;
  std::vector<float> deltas_;
  std::vector<double> gains_;
};

// Bytes of the tree part of the payload (roots, count, records), as write() produces them.
size_t tree_bytes(const CoefficientTree& tree, format::Precision precision);

}  // namespace sphc
