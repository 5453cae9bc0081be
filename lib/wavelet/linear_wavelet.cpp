// `wavelet-linear`: the adaptive linear (vertex) wavelet quad-tree on the icosahedron, with
// or without lifting (survey Sec. 3.8, Eq. 5-7, Listing 8).
//
// Payload: 12 vertices x channels values (lambda at the icosahedron's vertices), then the
// coefficient tree (wavelet/coefficient_tree.h): per node the deltas on its edge midpoints
// M0, M1, M2 (three per channel). A midpoint shared by two subdivided neighbours is stored in
// both (survey: "stores delta values on m_i locations twice").
// Fit: the vertex basis interpolates, so lambda at a vertex is the target's value there
// (its continuous lookup); Eq. 6 predicts each midpoint from its edge's ends and Eq. 7 lifts
// with the children's deltas. The budget keeps the rate-distortion-best subtree, with the
// gain of a node estimated as (A / 8) sum delta^2: the squared norm of the hat at M_i inside
// a cell of area A (three children of area A/4, integral of a hat squared = area / 6 each).
// Precision q: the complete analysis tree, quantized and zerotree-coded (wavelet/quantized_tree.h):
// the u16 step code, then the range-coded stream to the end of the payload.
#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "core/sphere.h"
#include "format/blob.h"
#include "format/quantizer.h"
#include "wavelet/coefficient_tree.h"
#include "wavelet/icosahedron.h"
#include "wavelet/linear_lifting.h"
#include "wavelet/quantized_tree.h"
#include "wavelet/wavelet_families.h"

namespace sphc {
namespace {

using icosahedron::FlatTriangle;
constexpr int kFaces = icosahedron::kFaceCount;
constexpr int kVertices = icosahedron::kVertexCount;
constexpr int kMaxC = format::kMaxChannels;

class LinearWaveletModel final : public Model {
 public:
  LinearWaveletModel(ModelContext context, int levels, bool lift) : Model(context), levels_(levels), lift_(lift) {
    tree_.values_per_node = 3 * channels();
    lambda_.assign(static_cast<size_t>(kVertices) * channels(), 0.0f);
  }

  ModelKind kind() const override { return ModelKind::kLinearWavelet; }
  std::string spec() const override {
    return std::string("wavelet-linear:") + (levels_ == 0 ? "" : "levels=" + std::to_string(levels_) + ",") +
           "lift=" + (lift_ ? "1" : "0");
  }
  void write_config(format::ByteWriter& w) const override {
    w.varint(static_cast<uint64_t>(levels_));
    w.u8(lift_ ? 1 : 0);
  }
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
      return decode_quantized_tree(shape(), code_, 2 + bytes.size(), lambda_, tree_);
    }
    for (float& v : lambda_) {
      v = r.value(context().precision);
      if (r.ok() && !std::isfinite(v)) return Status::Corrupt("wavelet-linear: a vertex value is not finite");
    }
    if (!r.ok()) return r.status();
    return tree_.read(r, context().precision, 3 * channels(), levels_);
  }

  Status fit(const Target& target, const FitOptions& options, FitSummary* summary) override;
  void eval(const Vec3& d, float* out) const override;

  nlohmann::json describe() const override {
    nlohmann::json j{{"levels", levels_}, {"lift", lift_}, {"nodes", tree_.node_count()},
                     {"coefficients", 3 * tree_.node_count() + kVertices}};
    if (quantized()) j["step"] = format::step_from_code(code_.step_code);
    return j;
  }

 private:
  bool quantized() const { return context().precision == Precision::kQuantized; }
  QuantizedTreeShape shape() const { return {levels_, channels(), linear_tree_basis(levels_, lift_)}; }

  int levels_;
  bool lift_;
  std::vector<float> lambda_;
  CoefficientTree tree_;
  QuantizedTreeCode code_;  // quantized: what the payload stores
};

void LinearWaveletModel::eval(const Vec3& d, float* out) const {
  const int ch = channels();
  icosahedron::FaceCoord fc = icosahedron::locate(d);
  const auto& face = icosahedron::faces()[fc.face];
  double l[3][kMaxC];
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < ch; ++k) l[i][k] = lambda_[face[i] * ch + k];
  }
  uint32_t node = tree_.roots[fc.face];
  while (node != CoefficientTree::kNone) {
    const int c = icosahedron::descend(fc.bary);
    const float* delta = tree_.delta(node);
    const uint32_t first = tree_.first_child[node];
    double m[3][kMaxC];
    for (int k = 0; k < ch; ++k) {
      m[0][k] = delta[k] + 0.5 * (l[1][k] + l[2][k]);
      m[1][k] = delta[ch + k] + 0.5 * (l[0][k] + l[2][k]);
      m[2][k] = delta[2 * ch + k] + 0.5 * (l[0][k] + l[1][k]);
    }
    if (lift_ && first != CoefficientTree::kNone) {
      for (int i = 0; i < 3; ++i) {
        for (const LiftTerm& t : kLiftIncidence[i]) {
          const float* cd = tree_.delta(first + t.child) + t.edge * ch;
          for (int k = 0; k < ch; ++k) m[i][k] -= kLiftWeight * cd[k];
        }
      }
    }
    // The child's corners, in the order of icosahedron::child_triangle.
    static constexpr int kCorner[4][3] = {{-1, 2, 1}, {2, -2, 0}, {1, 0, -3}, {0, 1, 2}};
    double next[3][kMaxC];
    for (int i = 0; i < 3; ++i) {
      const int s = kCorner[c][i];
      const double* src = s >= 0 ? m[s] : l[-s - 1];
      for (int k = 0; k < ch; ++k) next[i][k] = src[k];
    }
    std::copy(&next[0][0], &next[0][0] + 3 * kMaxC, &l[0][0]);
    node = first == CoefficientTree::kNone ? CoefficientTree::kNone : first + c;
  }
  const icosahedron::Barycentric& q = fc.bary;
  for (int k = 0; k < ch; ++k) out[k] = static_cast<float>(q.a * l[0][k] + q.b * l[1][k] + q.c * l[2][k]);
}

struct LinearAnalysis {
  const Target& target;
  int levels, channels;
  bool lift;
  DenseTree& tree;

  // Values: f0..f2 at the triangle's corners (channels each).
  void run(int face, int level, size_t k, const FlatTriangle& t, const double* f0, const double* f1,
           const double* f2) const {
    double fm[3][kMaxC];
    const Vec3 mid[3] = {(t.p[1] + t.p[2]) * 0.5, (t.p[0] + t.p[2]) * 0.5, (t.p[0] + t.p[1]) * 0.5};
    for (int i = 0; i < 3; ++i) {
      float v[kMaxC];
      target.lookup(normalize(mid[i]), v);
      for (int c = 0; c < channels; ++c) fm[i][c] = v[c];
    }
    const bool has_children = level + 1 < levels;
    if (has_children) {
      const double* corners[4][3] = {{f0, fm[2], fm[1]}, {fm[2], f1, fm[0]}, {fm[1], fm[0], f2}, {fm[0], fm[1], fm[2]}};
      for (int c = 0; c < 4; ++c) {
        run(face, level + 1, 4 * k + c, icosahedron::child_triangle(t, c), corners[c][0], corners[c][1], corners[c][2]);
      }
    }
    const size_t node = tree.index(face, level, k);
    float* delta = tree.delta(node);
    const double* ends[3][2] = {{f1, f2}, {f0, f2}, {f0, f1}};
    double energy = 0;
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < channels; ++c) {
        double d = fm[i][c] - 0.5 * (ends[i][0][c] + ends[i][1][c]);  // Eq. 6
        if (lift && has_children) {
          // Eq. 7: lambda~_Mi = lambda_Mi + 1/4 sum of the incident child deltas.
          for (const LiftTerm& term : kLiftIncidence[i]) {
            d += kLiftWeight * tree.delta(tree.index(face, level + 1, 4 * k + term.child))[term.edge * channels + c];
          }
        }
        delta[i * channels + c] = static_cast<float>(d);
        energy += d * d;
      }
    }
    tree.gain(node) = icosahedron::solid_angle(t) / 8.0 * energy;
  }
};

Status LinearWaveletModel::fit(const Target& target, const FitOptions& options, FitSummary* summary) {
  if (target.channels() != channels()) return Status::Invalid("target has a different channel count than the model");
  if (target.size() == 0) return Status::Invalid("the target has no samples in the domain");
  // Quantized: two levels deeper than the float default, at most kMaxFitLevels. The
  // interpolating analysis leaves an error floor at sharp peaks set by the finest vertex
  // spacing, whatever the storage (blender-sunrise: RMSE 22.2 at 8 levels at any budget, 14.1
  // at 9; pmndrs-sunset 512 x 256: 0.49 / 0.34 / 0.16 at 7 / 8 / 9 levels at 4 KB), and the
  // zerotree coder pays almost nothing for the zero subtrees a deeper tree adds
  // (docs/wavelets.md). Not so for haar, whose cells finer than the pixels hold only
  // interpolation detail that costs bits (measured worse at +1).
  if (levels_ == 0) {
    levels_ = quantized() ? std::min(kMaxFitLevels, auto_wavelet_levels(target) + 2) : auto_wavelet_levels(target);
  }
  const int ch = channels();
  std::vector<double> vertex(static_cast<size_t>(kVertices) * ch);
  for (int v = 0; v < kVertices; ++v) {
    float value[kMaxC];
    target.lookup(icosahedron::vertices()[v], value);
    for (int k = 0; k < ch; ++k) {
      vertex[v * ch + k] = value[k];
      lambda_[v * ch + k] = value[k];
    }
  }
  DenseTree dense(levels_, 3 * ch);
  const LinearAnalysis analysis{target, levels_, ch, lift_, dense};
  parallel_chunks(kFaces, 1, options.threads, [&](size_t f, size_t, size_t) {
    const auto& face = icosahedron::faces()[f];
    analysis.run(static_cast<int>(f), 0, 0, icosahedron::face_triangle(static_cast<int>(f)), &vertex[face[0] * ch],
                 &vertex[face[1] * ch], &vertex[face[2] * ch]);
  });
  if (quantized()) {
    format::ByteWriter config;
    write_config(config);
    std::string note;
    const Status coded = quantize_tree_within(shape(), dense, config.size(), context().budget, lambda_, tree_, code_, note);
    if (!coded.ok()) return Status::Invalid(spec() + ": " + coded.message());
    if (summary) {
      summary->method = std::string("linear vertex wavelet analysis") + (lift_ ? " with lifting" : "") +
                        " + quantization (zerotree, range coded)";
      summary->termination = "converged";
      summary->notes.push_back(note);
    }
    return Status::Ok();
  }
  if (context().budget == 0) {
    tree_ = dense.keep_all();
  } else {
    format::ByteWriter config;
    write_config(config);
    const size_t top = lambda_.size() * format::bytes_per_value(context().precision);
    tree_ = dense.prune_to_budget(
        context().budget, [&](size_t tree) { return format::blob_size(config.size(), top + tree); }, context().precision);
  }
  // Keep in memory what the blob stores, so the model and its decoded blob agree.
  tree_.round_to(context().precision);
  for (float& v : lambda_) v = format::stored_value(v, context().precision);
  if (summary) {
    summary->method = std::string("linear vertex wavelet analysis") + (lift_ ? " with lifting" : "") +
                      " + rate-distortion pruning";
    summary->termination = "converged";
    summary->notes.push_back("levels " + std::to_string(levels_) + ", kept " + std::to_string(tree_.node_count()) +
                             " of " + std::to_string(dense.node_count()) + " nodes");
  }
  return Status::Ok();
}

}  // namespace

TreeBasis linear_tree_basis(int levels, bool lift) {
  // A vertex value is a hat over its 5 level-0 faces (area A0 = 4 pi / 20 each, a hat squared
  // integrates to A / 6 per triangle); a delta of a cell of area A is the hat of its edge
  // midpoint over 3 children of area A / 4: A / 8 (planar values; tests measure them).
  (void)lift;
  TreeBasis b;
  b.top_count = kVertices;
  const double a0 = 4 * kPi / kFaces;
  b.top_energy = 5 * a0 / 6;
  for (int l = 0; l < levels; ++l) b.delta_energy.push_back(a0 / std::ldexp(1.0, 2 * l) / 8);
  return b;
}

ModelFamily linear_wavelet_family() {
  ModelFamily f;
  f.name = "wavelet-linear";
  f.kind = ModelKind::kLinearWavelet;
  f.summary = "adaptive linear vertex wavelet quad-tree on the icosahedron, optionally lifted";
  f.section = "3.8";
  f.params = {{"levels", "finest split level of the analysis (default: from the input's resolution)", "", {}},
              {"lift", "1: lifted basis (Eq. 7), 0: plain interpolating basis", "1", {"0", "1"}}};
  f.domains = {Domain::kSphere};
  f.quantized = true;
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const auto levels = params.get_int("levels", 1, kMaxFitLevels);
    if (params.has("levels") && !levels) return Status::Invalid("wavelet-linear: bad levels");
    const auto lift = params.get_bool("lift");
    auto model = std::make_unique<LinearWaveletModel>(context, levels ? static_cast<int>(*levels) : 0, lift.value_or(true));
    if (context.budget != 0 && model_blob_size(*model) > context.budget) {
      return Status::Invalid("budget of " + std::to_string(context.budget) +
                             " bytes is too small for wavelet-linear: the 12 vertex values need " +
                             std::to_string(model_blob_size(*model)) + " bytes");
    }
    return std::unique_ptr<Model>(std::move(model));
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const uint64_t levels = config.varint();
    const uint8_t lift = config.u8();
    if (!config.ok()) return config.status();
    if (levels < 1 || levels > kMaxWaveletLevels) {
      return Status::Corrupt("wavelet-linear: levels " + std::to_string(levels) + " out of range [1, " +
                             std::to_string(kMaxWaveletLevels) + "]");
    }
    if (lift > 1) return Status::Corrupt("wavelet-linear: lift flag " + std::to_string(lift) + " is not 0 or 1");
    return std::unique_ptr<Model>(std::make_unique<LinearWaveletModel>(context, static_cast<int>(levels), lift == 1));
  };
  return f;
}

}  // namespace sphc
