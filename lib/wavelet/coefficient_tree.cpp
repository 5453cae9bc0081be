#include "wavelet/coefficient_tree.h"

#include "core/half.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace sphc {
namespace {

size_t pointer_bytes(uint32_t index) {
  return format::varint_size(index == CoefficientTree::kNone ? 0 : uint64_t{index} + 1);
}

}  // namespace

void CoefficientTree::write(format::ByteWriter& w, format::Precision precision) const {
  for (uint32_t root : roots) w.varint(root == kNone ? 0 : uint64_t{root} + 1);
  w.varint(node_count());
  for (size_t n = 0; n < node_count(); ++n) {
    w.varint(first_child[n] == kNone ? 0 : uint64_t{first_child[n]} + 1);
    for (int k = 0; k < values_per_node; ++k) w.value(deltas[n * values_per_node + k], precision);
  }
}

void CoefficientTree::round_to(format::Precision precision) {
  for (float& v : deltas) v = format::stored_value(v, precision);
}

size_t tree_bytes(const CoefficientTree& tree, format::Precision precision) {
  size_t bytes = format::varint_size(tree.node_count());
  for (uint32_t root : tree.roots) bytes += pointer_bytes(root);
  for (uint32_t child : tree.first_child) bytes += pointer_bytes(child);
  return bytes + tree.node_count() * tree.values_per_node * format::bytes_per_value(precision);
}

Status CoefficientTree::read(format::ByteReader& r, format::Precision precision, int per_node, int max_depth) {
  values_per_node = per_node;
  std::array<uint64_t, icosahedron::kFaceCount> raw_roots;
  for (auto& root : raw_roots) root = r.varint();
  const uint64_t count = r.varint();
  if (!r.ok()) return r.status();
  // Each record holds at least a one-byte pointer and its values.
  const size_t record_min = 1 + static_cast<size_t>(per_node) * format::bytes_per_value(precision);
  if (!r.remaining_at_least(count, record_min, "wavelet tree nodes")) return r.status();
  for (int f = 0; f < icosahedron::kFaceCount; ++f) {
    if (raw_roots[f] > count) {
      return Status::Corrupt("wavelet tree: root of face " + std::to_string(f) + " points to node " +
                             std::to_string(raw_roots[f] - 1) + ", but there are " + std::to_string(count) + " nodes");
    }
    roots[f] = raw_roots[f] == 0 ? kNone : static_cast<uint32_t>(raw_roots[f] - 1);
  }
  first_child.assign(count, kNone);
  deltas.assign(count * per_node, 0.0f);
  for (size_t n = 0; n < count; ++n) {
    const uint64_t child = r.varint();
    if (child != 0) {
      const uint64_t first = child - 1;
      // Children strictly after their parent: no record can reach itself or an ancestor.
      if (first <= n) {
        return Status::Corrupt("wavelet tree: node " + std::to_string(n) + " points back to node " +
                               std::to_string(first) + " (cycles and back references are not allowed)");
      }
      if (first + 4 > count) {
        return Status::Corrupt("wavelet tree: node " + std::to_string(n) + " has children " + std::to_string(first) +
                               ".." + std::to_string(first + 3) + " beyond the " + std::to_string(count) + " nodes");
      }
      first_child[n] = static_cast<uint32_t>(first);
    }
    for (int k = 0; k < per_node; ++k) {
      const float v = r.value(precision);
      if (!std::isfinite(v)) return Status::Corrupt("wavelet tree: a delta of node " + std::to_string(n) + " is not finite");
      deltas[n * per_node + k] = v;
    }
    if (!r.ok()) return r.status();
  }
  // Every node exactly once: from a root or from one parent's block; depth within the levels.
  std::vector<uint8_t> depth(count, 0), referenced(count, 0);
  for (uint32_t root : roots) {
    if (root == kNone) continue;
    if (referenced[root]++) return Status::Corrupt("wavelet tree: node " + std::to_string(root) + " is the root of two faces");
  }
  for (size_t n = 0; n < count; ++n) {
    if (!referenced[n]) return Status::Corrupt("wavelet tree: node " + std::to_string(n) + " is not reachable from any face");
    if (first_child[n] == kNone) continue;
    if (depth[n] + 1 >= max_depth) {
      return Status::Corrupt("wavelet tree: node " + std::to_string(n) + " has children below the model's " +
                             std::to_string(max_depth) + " levels");
    }
    for (uint32_t c = first_child[n]; c < first_child[n] + 4; ++c) {
      if (referenced[c]++) return Status::Corrupt("wavelet tree: node " + std::to_string(c) + " has two parents");
      depth[c] = static_cast<uint8_t>(depth[n] + 1);
    }
  }
  return Status::Ok();
}

DenseTree::DenseTree(int levels, int values_per_node) : levels_(levels), values_per_node_(values_per_node) {
  offset_.assign(levels + 1, 0);
  for (int l = 0; l < levels; ++l) offset_[l + 1] = offset_[l] + icosahedron::kFaceCount * (size_t{1} << (2 * l));
  deltas_.assign(node_count() * values_per_node, 0.0f);
  gains_.assign(node_count(), 0.0);
}

struct DenseTree::Plan {
  std::vector<size_t> order;           // kept dense nodes in stored order
  std::vector<uint8_t> with_children;  // per dense node: its child block is kept
  std::array<uint8_t, icosahedron::kFaceCount> root{};  // per face: its root node is kept
  size_t bytes = 0;                    // tree bytes of this plan (exact)
};

// mu < 0 keeps every node.
DenseTree::Plan DenseTree::plan(double mu, double value_bytes) const {
  Plan p;
  p.with_children.assign(node_count(), 0);
  // Rate estimate for the decision: the values plus a two-byte child pointer.
  const double node_cost = value_bytes + 2.0;
  std::vector<double> value(node_count(), 0.0);
  for (int l = levels_ - 1; l >= 0; --l) {
    const size_t per_face = size_t{1} << (2 * l);
    for (int f = 0; f < icosahedron::kFaceCount; ++f) {
      for (size_t k = 0; k < per_face; ++k) {
        const size_t n = index(f, l, k);
        double v = gains_[n] - mu * node_cost;
        if (l + 1 < levels_) {
          double block = 0;
          for (int c = 0; c < 4; ++c) block += value[index(f, l + 1, 4 * k + c)];
          if (block > 0 || mu < 0) {
            v += block;
            p.with_children[n] = 1;
          }
        }
        value[n] = v;
      }
    }
  }
  for (int f = 0; f < icosahedron::kFaceCount; ++f) p.root[f] = value[index(f, 0, 0)] > 0 || mu < 0;
  layout(p, value_bytes);
  return p;
}

void DenseTree::layout(Plan& p, double value_bytes) const {
  p.order.clear();
  // Breadth-first order: kept roots first, then each child block appended when its parent is
  // reached, so blocks are consecutive and always after their parent.
  std::vector<uint8_t> level_of;
  for (int f = 0; f < icosahedron::kFaceCount; ++f) {
    const size_t root = index(f, 0, 0);
    if (p.root[f]) {
      p.order.push_back(root);
      level_of.push_back(0);
    }
  }
  size_t bytes = icosahedron::kFaceCount - p.order.size();  // empty root pointers
  for (size_t i = 0; i < p.order.size(); ++i) bytes += format::varint_size(i + 1);
  for (size_t i = 0; i < p.order.size(); ++i) {
    const size_t n = p.order[i];
    const int l = level_of[i];
    if (!p.with_children[n]) {
      bytes += 1;
      continue;
    }
    bytes += format::varint_size(p.order.size() + 1);
    const size_t local = n - offset_[l];  // face * 4^l + k
    const int f = static_cast<int>(local >> (2 * l));
    const size_t k = local - (static_cast<size_t>(f) << (2 * l));
    for (int c = 0; c < 4; ++c) {
      p.order.push_back(index(f, l + 1, 4 * k + c));
      level_of.push_back(static_cast<uint8_t>(l + 1));
    }
  }
  p.bytes = bytes + format::varint_size(p.order.size()) + p.order.size() * static_cast<size_t>(value_bytes);
}

CoefficientTree DenseTree::materialize(const Plan& p) const {
  CoefficientTree t;
  t.values_per_node = values_per_node_;
  const size_t count = p.order.size();
  t.first_child.assign(count, CoefficientTree::kNone);
  t.deltas.resize(count * values_per_node_);
  size_t next = 0;
  // Replays the breadth-first numbering of plan().
  for (int f = 0; f < icosahedron::kFaceCount; ++f) {
    if (next < count && p.order[next] == index(f, 0, 0)) t.roots[f] = static_cast<uint32_t>(next++);
  }
  for (size_t i = 0; i < count; ++i) {
    const size_t n = p.order[i];
    std::copy(delta(n), delta(n) + values_per_node_, t.deltas.begin() + i * values_per_node_);
    if (p.with_children[n]) {
      t.first_child[i] = static_cast<uint32_t>(next);
      next += 4;
    }
  }
  return t;
}

// The multiplier only reaches the convex hull of the rate-distortion curve; the bytes left
// go to the single additions (a missing root, or a child block under a kept node) with the
// best gain per byte that still fit, one at a time.
void DenseTree::fill_greedily(Plan& p, double value_bytes, const std::function<bool(const Plan&)>& fits) const {
  for (int round = 0; round < 256; ++round) {
    struct Candidate {
      double ratio;
      int face;       // >= 0: add this face's root
      size_t parent;  // else: add this node's children
    };
    std::vector<Candidate> candidates;
    for (int f = 0; f < icosahedron::kFaceCount; ++f) {
      if (!p.root[f]) candidates.push_back({gains_[index(f, 0, 0)] / (value_bytes + 1), f, 0});
    }
    for (size_t n : p.order) {
      if (p.with_children[n]) continue;
      const int l = level_of_node(n);
      if (l + 1 >= levels_) continue;
      const size_t local = n - offset_[l];
      const int f = static_cast<int>(local >> (2 * l));
      const size_t k = local - (static_cast<size_t>(f) << (2 * l));
      double g = 0;
      for (int c = 0; c < 4; ++c) g += gains_[index(f, l + 1, 4 * k + c)];
      candidates.push_back({g / (4 * (value_bytes + 1) + 2), -1, n});
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.ratio > b.ratio; });
    bool added = false;
    // The best few only: each try re-lays the tree out.
    if (candidates.size() > 32) candidates.resize(32);
    for (const Candidate& cand : candidates) {
      if (cand.ratio <= 0) break;
      if (cand.face >= 0) p.root[cand.face] = 1;
      else p.with_children[cand.parent] = 1;
      layout(p, value_bytes);
      if (fits(p)) {
        added = true;
        break;
      }
      if (cand.face >= 0) p.root[cand.face] = 0;
      else p.with_children[cand.parent] = 0;
    }
    layout(p, value_bytes);
    if (!added) return;
  }
}

int DenseTree::level_of_node(size_t n) const {
  int l = 0;
  while (l + 1 <= levels_ && offset_[l + 1] <= n) ++l;
  return l;
}

CoefficientTree DenseTree::keep_all() const {
  return materialize(plan(-1.0, 0.0));
}

CoefficientTree DenseTree::prune_to_budget(size_t budget_bytes, const std::function<size_t(size_t)>& blob_bytes,
                                           format::Precision precision) const {
  const double value_bytes = static_cast<double>(values_per_node_ * format::bytes_per_value(precision));
  auto fits = [&](const Plan& p) { return blob_bytes(p.bytes) <= budget_bytes; };
  double max_gain = 0;
  for (double g : gains_) max_gain = std::max(max_gain, g);
  // With mu above every gain per byte nothing is kept; the caller checked that this fits.
  double hi = std::max(max_gain, 1e-300) / (value_bytes + 2.0) * 2.0 + 1e-300;
  Plan best = plan(hi, value_bytes);
  Plan everything = plan(-1.0, value_bytes);
  if (fits(everything)) return materialize(everything);
  if (!fits(best)) return materialize(best);  // the caller reports the overrun
  // Bisection in log(mu): gains span many decades on HDR input.
  double lo = hi * 1e-30;
  if (fits(plan(lo, value_bytes))) return materialize(plan(lo, value_bytes));
  for (int it = 0; it < 64; ++it) {
    const double mid = std::sqrt(lo * hi);
    Plan p = plan(mid, value_bytes);
    if (fits(p)) {
      hi = mid;
      best = std::move(p);
    } else {
      lo = mid;
    }
    if (hi / lo < 1.0 + 1e-6) break;
  }
  fill_greedily(best, value_bytes, fits);
  return materialize(best);
}

}  // namespace sphc
