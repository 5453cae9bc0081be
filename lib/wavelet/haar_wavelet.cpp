// `haar`: the adaptive Haar quad-tree on the icosahedron (survey Sec. 3.8, Eq. 4, Listing 8),
// area-weighted so that the basis is orthonormal on the sphere (wavelet/haar_split.h).
//
// Payload: 20 faces x channels values (the face means lambda), then the coefficient tree
// (wavelet/coefficient_tree.h) with three deltas per channel per node.
// Fit ("analysis from the target's samples"): every sample falls in one finest cell (level L);
// a cell's mean is the solid-angle-weighted mean of its samples, or the target's lookup at
// the cell's centre when no sample falls in it; means and deltas go up the tree by Eq. 4; the
// budget keeps the rate-distortion-best subtree (DenseTree::prune_to_budget).
// Precision q: the complete analysis tree, quantized and zerotree-coded (wavelet/quantized_tree.h):
// the u16 step code, then the range-coded stream to the end of the payload.
#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "core/sphere.h"
#include "format/blob.h"
#include "format/quantizer.h"
#include "wavelet/coefficient_tree.h"
#include "wavelet/haar_split.h"
#include "wavelet/icosahedron.h"
#include "wavelet/quantized_tree.h"
#include "wavelet/wavelet_families.h"

namespace sphc {
namespace {

using icosahedron::FlatTriangle;
constexpr int kFaces = icosahedron::kFaceCount;

class HaarWaveletModel final : public Model {
 public:
  HaarWaveletModel(ModelContext context, int levels) : Model(context), levels_(levels) {
    tree_.values_per_node = 3 * channels();
    lambda_.assign(static_cast<size_t>(kFaces) * channels(), 0.0f);
  }

  ModelKind kind() const override { return ModelKind::kHaarWavelet; }
  std::string spec() const override {
    return levels_ == 0 ? "haar" : "haar:levels=" + std::to_string(levels_);
  }
  void write_config(format::ByteWriter& w) const override { w.varint(static_cast<uint64_t>(levels_)); }

  void write_payload(format::ByteWriter& w) const override {
    if (quantized()) {
      w.u16(code_.step_code);
      w.append(code_.bytes);
      return;
    }
    for (float v : lambda_) w.value(v, context().precision);
    tree_.write(w, context().precision);
  }

  Status read_payload(format::ByteReader& r) override {
    if (quantized()) {
      code_.step_code = r.u16();
      if (!r.ok()) return r.status();
      const auto bytes = r.take(r.remaining());
      code_.bytes.assign(bytes.begin(), bytes.end());
      SPHC_RETURN_IF_ERROR(decode_quantized_tree(shape(), code_, 2 + bytes.size(), lambda_, tree_));
      prepare_synthesis();
      return Status::Ok();
    }
    for (float& v : lambda_) {
      v = r.value(context().precision);
      if (r.ok() && !std::isfinite(v)) return Status::Corrupt("haar: a face mean is not finite");
    }
    if (!r.ok()) return r.status();
    SPHC_RETURN_IF_ERROR(tree_.read(r, context().precision, 3 * channels(), levels_));
    prepare_synthesis();
    return Status::Ok();
  }

  Status fit(const Target& target, const FitOptions& options, FitSummary* summary) override;

  void eval(const Vec3& d, float* out) const override {
    const int ch = channels();
    icosahedron::FaceCoord fc = icosahedron::locate(d);
    double v[format::kMaxChannels];
    for (int k = 0; k < ch; ++k) v[k] = lambda_[fc.face * ch + k];
    uint32_t node = tree_.roots[fc.face];
    while (node != CoefficientTree::kNone) {
      const int c = icosahedron::descend(fc.bary);
      // Column c of the (area-weighted) H^T applied to the node's three deltas.
      const float* g = synthesis_.data() + static_cast<size_t>(node) * 12;
      const float* delta = tree_.delta(node);
      for (int k = 0; k < ch; ++k) {
        v[k] += static_cast<double>(g[c]) * delta[k] + static_cast<double>(g[4 + c]) * delta[ch + k] +
                static_cast<double>(g[8 + c]) * delta[2 * ch + k];
      }
      const uint32_t first = tree_.first_child[node];
      node = first == CoefficientTree::kNone ? CoefficientTree::kNone : first + c;
    }
    for (int k = 0; k < ch; ++k) out[k] = static_cast<float>(v[k]);
  }

  nlohmann::json describe() const override {
    nlohmann::json j{{"levels", levels_}, {"nodes", tree_.node_count()}, {"coefficients", 3 * tree_.node_count() + kFaces},
                     {"area_weighted", true}};
    if (quantized()) j["step"] = format::step_from_code(code_.step_code);
    return j;
  }

 private:
  bool quantized() const { return context().precision == Precision::kQuantized; }
  QuantizedTreeShape shape() const { return {levels_, channels(), haar_tree_basis(levels_)}; }

  // Per node, the 3 x 4 synthesis weights of its split (from the exact child solid angles).
  void prepare_synthesis();

  int levels_;  // 0 until resolved by fit (auto) or given
  std::vector<float> lambda_;
  CoefficientTree tree_;
  QuantizedTreeCode code_;  // quantized: what the payload stores
  std::vector<float> synthesis_;
};

std::array<double, 4> child_areas(const FlatTriangle& t) {
  std::array<double, 4> a;
  for (int c = 0; c < 4; ++c) a[c] = icosahedron::solid_angle(icosahedron::child_triangle(t, c));
  return a;
}

void HaarWaveletModel::prepare_synthesis() {
  synthesis_.assign(tree_.node_count() * 12, 0.0f);
  struct Item {
    uint32_t node;
    FlatTriangle tri;
  };
  std::vector<Item> stack;
  for (int f = 0; f < kFaces; ++f) {
    if (tree_.roots[f] != CoefficientTree::kNone) stack.push_back({tree_.roots[f], icosahedron::face_triangle(f)});
  }
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    const HaarSplit split = haar_split(child_areas(item.tri));
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 4; ++c) synthesis_[item.node * 12 + k * 4 + c] = static_cast<float>(split.synthesis[k][c]);
    }
    const uint32_t first = tree_.first_child[item.node];
    if (first == CoefficientTree::kNone) continue;
    for (int c = 0; c < 4; ++c) stack.push_back({first + c, icosahedron::child_triangle(item.tri, c)});
  }
}

// Recursive analysis of one face: returns the cell mean in `mean` (channels values).
struct HaarAnalysis {
  const Target& target;
  int levels, channels;
  const std::vector<double>& leaf_sum;     // per finest cell, channels values
  const std::vector<double>& leaf_weight;  // per finest cell, solid angle of its samples
  DenseTree& tree;

  void run(int face, int level, size_t k, const FlatTriangle& tri, double* mean) const {
    if (level == levels) {
      const size_t leaf = (static_cast<size_t>(face) << (2 * levels)) + k;
      if (leaf_weight[leaf] > 0) {
        for (int ch = 0; ch < channels; ++ch) mean[ch] = leaf_sum[leaf * channels + ch] / leaf_weight[leaf];
      } else {
        float v[format::kMaxChannels];
        target.lookup(icosahedron::direction_at(tri, {}), v);
        for (int ch = 0; ch < channels; ++ch) mean[ch] = v[ch];
      }
      return;
    }
    double child_mean[4][format::kMaxChannels];
    for (int c = 0; c < 4; ++c) run(face, level + 1, 4 * k + c, icosahedron::child_triangle(tri, c), child_mean[c]);
    const std::array<double, 4> a = child_areas(tri);
    const double area = a[0] + a[1] + a[2] + a[3];
    const HaarSplit split = haar_split(a);
    const size_t node = tree.index(face, level, k);
    float* delta = tree.delta(node);
    double energy = 0;
    for (int ch = 0; ch < channels; ++ch) {
      mean[ch] = 0;
      for (int c = 0; c < 4; ++c) mean[ch] += a[c] * child_mean[c][ch];
      mean[ch] /= area;
      for (int kk = 0; kk < 3; ++kk) {
        double dv = 0;
        for (int c = 0; c < 4; ++c) dv += split.analysis[kk][c] * child_mean[c][ch];
        delta[kk * channels + ch] = static_cast<float>(dv);
        energy += dv * dv;
      }
    }
    // Parseval: dropping the node's deltas costs A * sum delta^2 of squared L2 error.
    tree.gain(node) = area * energy;
  }
};

Status HaarWaveletModel::fit(const Target& target, const FitOptions& options, FitSummary* summary) {
  if (target.channels() != channels()) return Status::Invalid("target has a different channel count than the model");
  if (target.size() == 0) return Status::Invalid("the target has no samples in the domain");
  if (levels_ == 0) levels_ = auto_wavelet_levels(target);
  const int ch = channels();
  const size_t leaves = static_cast<size_t>(kFaces) << (2 * levels_);
  // The finest cell of every sample, in parallel; accumulation in sample order (deterministic).
  std::vector<uint32_t> cell(target.size());
  parallel_chunks(target.size(), 16384, options.threads, [&](size_t begin, size_t end, size_t) {
    for (size_t s = begin; s < end; ++s) {
      icosahedron::FaceCoord fc = icosahedron::locate(target.direction(s));
      size_t k = 0;
      for (int l = 0; l < levels_; ++l) k = 4 * k + static_cast<size_t>(icosahedron::descend(fc.bary));
      cell[s] = static_cast<uint32_t>((static_cast<size_t>(fc.face) << (2 * levels_)) + k);
    }
  });
  std::vector<double> sum(leaves * ch, 0.0), weight(leaves, 0.0);
  for (size_t s = 0; s < target.size(); ++s) {
    const double w = target.solid_angle(s);
    const float* v = target.value(s);
    for (int k = 0; k < ch; ++k) sum[cell[s] * ch + k] += w * v[k];
    weight[cell[s]] += w;
  }
  DenseTree dense(levels_, 3 * ch);
  const HaarAnalysis analysis{target, levels_, ch, sum, weight, dense};
  parallel_chunks(kFaces, 1, options.threads, [&](size_t f, size_t, size_t) {
    double mean[format::kMaxChannels];
    analysis.run(static_cast<int>(f), 0, 0, icosahedron::face_triangle(static_cast<int>(f)), mean);
    for (int k = 0; k < ch; ++k) lambda_[f * ch + k] = static_cast<float>(mean[k]);
  });
  const size_t budget = context().budget;
  if (quantized()) {
    format::ByteWriter config;
    write_config(config);
    std::string note;
    const Status coded = quantize_tree_within(shape(), dense, config.size(), budget, lambda_, tree_, code_, note);
    if (!coded.ok()) return Status::Invalid(spec() + ": " + coded.message());
    prepare_synthesis();
    if (summary) {
      summary->method = "Haar analysis (area-weighted) + quantization (zerotree, range coded)";
      summary->termination = "converged";
      summary->notes.push_back(note);
    }
    return Status::Ok();
  }
  if (budget == 0) {
    tree_ = dense.keep_all();
  } else {
    format::ByteWriter config;
    write_config(config);
    const size_t top = lambda_.size() * format::bytes_per_value(context().precision);
    tree_ = dense.prune_to_budget(
        budget, [&](size_t tree) { return format::blob_size(config.size(), top + tree); }, context().precision);
  }
  prepare_synthesis();
  // Keep in memory what the blob stores, so the model and its decoded blob agree.
  tree_.round_to(context().precision);
  for (float& v : lambda_) v = format::stored_value(v, context().precision);
  if (summary) {
    summary->method = "Haar analysis (area-weighted) + rate-distortion pruning";
    summary->termination = "converged";
    double total = 0;
    for (size_t n = 0; n < dense.node_count(); ++n) total += dense.gain(n);
    summary->notes.push_back("levels " + std::to_string(levels_) + ", kept " + std::to_string(tree_.node_count()) +
                             " of " + std::to_string(dense.node_count()) + " nodes");
    summary->initial_cost = total;
  }
  return Status::Ok();
}

}  // namespace

TreeBasis haar_tree_basis(int levels) {
  // Orthonormal (haar_split.h): a unit mean-normalized value of a cell of area A adds exactly
  // A of squared L2 error; per level the mean cell area 4 pi / (20 4^l).
  TreeBasis b;
  b.top_count = kFaces;
  b.top_energy = 4 * kPi / kFaces;
  for (int l = 0; l < levels; ++l) b.delta_energy.push_back(4 * kPi / kFaces / std::ldexp(1.0, 2 * l));
  return b;
}

ModelFamily haar_family() {
  ModelFamily f;
  f.name = "haar";
  f.kind = ModelKind::kHaarWavelet;
  f.summary = "adaptive Haar wavelet quad-tree on the icosahedron, area-weighted, pruned to the budget";
  f.section = "3.8";
  f.params = {{"levels", "finest split level of the analysis (default: from the input's resolution)", "", {}}};
  f.domains = {Domain::kSphere};
  f.quantized = true;
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const auto levels = params.get_int("levels", 1, kMaxFitLevels);
    if (params.has("levels") && !levels) return Status::Invalid("haar: bad levels");
    auto model = std::make_unique<HaarWaveletModel>(context, levels ? static_cast<int>(*levels) : 0);
    if (context.budget != 0 && model_blob_size(*model) > context.budget) {
      return Status::Invalid("budget of " + std::to_string(context.budget) + " bytes is too small for haar: the 20 face means need " +
                             std::to_string(model_blob_size(*model)) + " bytes");
    }
    return std::unique_ptr<Model>(std::move(model));
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const uint64_t levels = config.varint();
    if (!config.ok()) return config.status();
    if (levels < 1 || levels > kMaxWaveletLevels) {
      return Status::Corrupt("haar: levels " + std::to_string(levels) + " out of range [1, " +
                             std::to_string(kMaxWaveletLevels) + "]");
    }
    return std::unique_ptr<Model>(std::make_unique<HaarWaveletModel>(context, static_cast<int>(levels)));
  };
  return f;
}

}  // namespace sphc
