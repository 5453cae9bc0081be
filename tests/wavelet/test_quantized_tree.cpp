// The quantized (precision q) payload of `haar` and `wavelet-linear` (wavelet/quantized_tree.h):
// the step scales against measured synthesis energies, budgets, bit-exact round trips,
// determinism, hostile payloads, and the issue-8 criterion on real maps.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <random>

#include "sample_maps.h"
#include "codec/codec.h"
#include "codec/encode.h"
#include "core/point_sets.h"
#include "eval/auto_select.h"
#include "format/blob.h"
#include "image/io.h"
#include "wavelet/icosahedron.h"
#include "wavelet/quantized_tree.h"
#include "wavelet_test_util.h"

namespace sphc {
using namespace wavelet_test;

namespace {

// A float (f32) payload with one unit delta: face 0 holds a chain of nodes down to `level`
// through child `path` (all deltas zero but delta `edge` of the last node), one channel.
std::vector<uint8_t> unit_delta_payload(int top_count, int level, int path, int edge) {
  format::ByteWriter w;
  for (int i = 0; i < top_count; ++i) w.value(0.0f, Precision::kF32);
  w.varint(1);  // face 0 -> node 0
  for (int f = 1; f < icosahedron::kFaceCount; ++f) w.varint(0);
  w.varint(static_cast<uint64_t>(1 + 4 * level));
  // Node 0 is the root; the block of node j's chain child starts at 1 + 4 (depth of j).
  int chain = 0;
  for (int n = 0; n < 1 + 4 * level; ++n) {
    const int depth = n == 0 ? 0 : (n - 1) / 4 + 1;
    const bool on_chain = n == chain;
    w.varint(on_chain && depth < level ? static_cast<uint64_t>(1 + 4 * depth + 1) : 0);
    for (int k = 0; k < 3; ++k) w.value(on_chain && depth == level && k == edge ? 1.0f : 0.0f, Precision::kF32);
    if (on_chain && depth < level) chain = 1 + 4 * depth + path;
  }
  return w.take();
}

std::unique_ptr<Model> decode_float_model(const std::string& family, int levels, bool lift,
                                          const std::vector<uint8_t>& payload) {
  ModelContext context;
  context.channels = 1;
  format::ByteWriter config;
  config.varint(static_cast<uint64_t>(levels));
  if (family == "wavelet-linear") config.u8(lift ? 1 : 0);
  format::ByteReader cr(config.bytes(), "config");
  auto model = Registry::instance().find(family)->decode(cr, context);
  REQUIRE(model.ok());
  format::ByteReader r(payload, "payload");
  REQUIRE(model.value()->read_payload(r).ok());
  return std::move(model.value());
}

// A float payload whose only nonzero value is top value `index` (a face mean or vertex value).
std::vector<uint8_t> unit_top_payload(int top_count, int index) {
  format::ByteWriter w;
  for (int i = 0; i < top_count; ++i) w.value(i == index ? 1.0f : 0.0f, Precision::kF32);
  for (int f = 0; f < icosahedron::kFaceCount; ++f) w.varint(0);
  w.varint(0);
  return w.take();
}

// Integral of f^2 over the given faces by the midpoint rule on their cells of level `depth`.
double energy_on_faces(const Model& model, int depth, const std::vector<int>& faces) {
  double sum = 0;
  std::vector<icosahedron::FlatTriangle> cells;
  for (int f : faces) cells.push_back(icosahedron::face_triangle(f));
  for (int l = 0; l < depth; ++l) {
    std::vector<icosahedron::FlatTriangle> next;
    for (const auto& t : cells)
      for (int c = 0; c < 4; ++c) next.push_back(icosahedron::child_triangle(t, c));
    cells.swap(next);
  }
  for (const auto& t : cells) {
    float v;
    model.eval(icosahedron::direction_at(t, {}), &v);
    sum += icosahedron::solid_angle(t) * v * v;
  }
  return sum;
}
double energy_on_face0(const Model& model, int depth) { return energy_on_faces(model, depth, {0}); }

double chain_cell_area(int level, int path) {
  icosahedron::FlatTriangle t = icosahedron::face_triangle(0);
  for (int l = 0; l < level; ++l) t = icosahedron::child_triangle(t, path);
  return icosahedron::solid_angle(t);
}

SphericalImage peaky_image() {
  const Vec3 sun = normalize(Vec3(0.4, -0.2, 0.6));
  return synthetic_equirect(128, 3, [&](const Vec3& d, float* out) {
    const double lobe = std::exp(300 * (dot(d, sun) - 1)) * 2000;
    for (int c = 0; c < 3; ++c) out[c] = static_cast<float>(lobe + 0.5 + 0.3 * d.z * (c + 1) - 0.05);
  });
}

const char* const kSpecs[] = {"haar:levels=5", "wavelet-linear:levels=5,lift=1", "wavelet-linear:levels=5,lift=0"};

}  // namespace

TEST_CASE("quantized tree: step scales follow the measured synthesis energies", "[wavelet][quantized]") {
  // The quantizer divides the step of level l by sqrt(E_l): E_l must be the squared norm of a
  // unit value's synthesis function there. Measured on hand-made trees, per level, child path
  // and delta; the basis uses the level's mean cell area, so the comparison is with the chain
  // cell's own area times the basis's energy per unit area.
  const int levels = 5;
  std::vector<int> all_faces(icosahedron::kFaceCount);
  for (int f = 0; f < icosahedron::kFaceCount; ++f) all_faces[f] = f;
  // Top values: a face mean is the face's indicator (area 4 pi / 20); a vertex value is the
  // hat over the vertex's five faces, 5 A / 6 for planar faces.
  for (int index : {0, 7}) {
    const auto haar = decode_float_model("haar", levels, false, unit_top_payload(20, index));
    CHECK(energy_on_faces(*haar, 3, all_faces) == Approx(haar_tree_basis(levels).top_energy).epsilon(1e-6));
    const auto linear = decode_float_model("wavelet-linear", levels, true, unit_top_payload(12, index));
    const double energy = energy_on_faces(*linear, 6, all_faces);
    INFO("vertex " << index << ": measured " << energy << ", basis " << linear_tree_basis(levels, true).top_energy);
    CHECK(energy == Approx(linear_tree_basis(levels, true).top_energy).epsilon(0.15));
  }
  for (int level = 0; level < 4; ++level) {
    const double mean_area = 4 * kPi / 20 / std::ldexp(1.0, 2 * level);
    for (int path : {0, 3}) {
      const double area = chain_cell_area(level, path);
      for (int edge = 0; edge < 3; ++edge) {
        INFO("level " << level << " path " << path << " delta " << edge);
        const auto haar = decode_float_model("haar", levels, false, unit_delta_payload(20, level, path, edge));
        const double haar_energy = energy_on_face0(*haar, level + 3);
        // Parseval: exactly the cell's area (midpoint rule exact on deeper cells).
        CHECK(haar_energy == Approx(area).epsilon(1e-4));
        CHECK(haar_tree_basis(levels).delta_energy[level] == Approx(mean_area).epsilon(1e-12));
        // Linear: the hat of an edge midpoint over three children, A / 8 for planar cells, with
        // or without lifting (its terms and their cross terms nearly cancel); the gnomonic
        // cells' Jacobian moves the measured value by up to about 15 % either way.
        for (bool lift : {false, true}) {
          const auto linear = decode_float_model("wavelet-linear", levels, lift, unit_delta_payload(12, level, path, edge));
          const double energy = energy_on_face0(*linear, level + 5);
          const double basis = linear_tree_basis(levels, lift).delta_energy[level];
          INFO("lift " << lift << ": measured " << energy / area << " per unit area, basis " << basis / mean_area);
          CHECK(energy / area > 0.8 * basis / mean_area);
          CHECK(energy / area < 1.2 * basis / mean_area);
        }
      }
    }
  }
}

TEST_CASE("quantized tree: within budget, uses it, bit-exact round trip, deterministic", "[wavelet][quantized]") {
  const SphericalImage image = peaky_image();
  const Target target(image, Domain::kSphere);
  for (const char* spec : kSpecs) {
    double previous = 1e300;
    for (size_t budget : {120, 400, 1500, 6000}) {
      INFO(spec << " budget " << budget);
      auto model = fit_model(spec, target, budget, Precision::kQuantized);
      const auto blob = encode_blob(*model);
      CHECK(blob.size() == model_blob_size(*model));
      CHECK(blob.size() <= budget);
      // (At 6000 bytes this small map's tree is complete at the finest step: nothing to buy.)
      if (budget <= 1500) CHECK(blob.size() > budget * 9 / 10);
      CHECK(blob[4] == 2);  // quantized blobs need format version 2
      auto decoded = decode_blob(blob);
      REQUIRE(decoded.ok());
      CHECK(encode_blob(*decoded->model) == blob);
      for (const Vec3& d : golden_ratio_points(300)) {
        float a[3], b[3];
        model->eval(d, a);
        decoded->model->eval(d, b);
        for (int c = 0; c < 3; ++c) REQUIRE(a[c] == b[c]);
      }
      // Deterministic for any thread count.
      auto again = make_model(spec, 3, budget, Precision::kQuantized);
      FitOptions one_thread;
      one_thread.threads = 1;
      REQUIRE(again->fit(target, one_thread, nullptr).ok());
      CHECK(encode_blob(*again) == blob);
      double sum = 0;
      for (size_t s = 0; s < target.size(); ++s) {
        float v[3];
        model->eval(target.direction(s), v);
        for (int c = 0; c < 3; ++c) sum += (v[c] - target.value(s)[c]) * (v[c] - target.value(s)[c]);
      }
      const double rmse = std::sqrt(sum / (3.0 * target.size()));
      CHECK(rmse < previous);
      previous = rmse;
    }
  }
}

TEST_CASE("quantized tree: -m auto tries haar@q and wavelet-linear@q", "[wavelet][quantized]") {
  const auto candidates = eval::default_candidates(Domain::kSphere);
  for (const char* spec : {"haar@q", "wavelet-linear@q"}) {
    INFO(spec);
    CHECK(std::find(candidates.begin(), candidates.end(), spec) != candidates.end());
  }
}

TEST_CASE("quantized tree: constant maps and one channel", "[wavelet][quantized]") {
  for (float level : {0.0f, 3.5f, 60000.0f}) {
    const SphericalImage image = synthetic_equirect(64, 1, [&](const Vec3&, float* out) { out[0] = level; });
    const Target target(image, Domain::kSphere);
    for (const char* spec : kSpecs) {
      INFO(spec << " level " << level);
      auto model = fit_model(spec, target, 200, Precision::kQuantized);
      for (const Vec3& d : golden_ratio_points(100)) {
        float v;
        model->eval(d, &v);
        REQUIRE(std::abs(v - level) <= 1e-3f * (1 + level));
      }
    }
  }
}

TEST_CASE("quantized tree: hostile payloads are refused or decode to a bounded finite tree", "[wavelet][quantized]") {
  std::mt19937 rng(23);
  for (const char* family : {"haar", "wavelet-linear"}) {
    for (int levels : {3, 12}) {
      ModelContext context;
      context.channels = 3;
      context.precision = Precision::kQuantized;
      format::ByteWriter config;
      config.varint(static_cast<uint64_t>(levels));
      if (std::string(family) == "wavelet-linear") config.u8(1);
      int refused = 0;
      for (int trial = 0; trial < 60; ++trial) {
        format::Blob blob;
        blob.header.format_version = 2;
        blob.header.kind = std::string(family) == "haar" ? ModelKind::kHaarWavelet : ModelKind::kLinearWavelet;
        blob.header.precision = Precision::kQuantized;
        blob.header.channels = 3;
        blob.config = config.bytes();
        blob.payload.resize(static_cast<size_t>(2 + rng() % 200));
        // Random bytes, all-ones (every bit decodes as "significant") or a huge step.
        const int kind = trial % 3;
        for (auto& b : blob.payload) b = kind == 1 ? 0xFF : static_cast<uint8_t>(rng());
        if (kind == 2) blob.payload[0] = blob.payload[1] = 0xFF;
        INFO(family << " levels " << levels << " trial " << trial);
        auto decoded = decode_blob(format::write_blob(blob));
        if (!decoded.ok()) {
          ++refused;
          const std::string m = decoded.status().message();
          CHECK((m.find("nodes in a payload") != std::string::npos || m.find("float range") != std::string::npos));
          continue;
        }
        const size_t nodes = decoded->model->describe()["nodes"].get<size_t>();
        CHECK(nodes <= kMaxTreeNodesFloor + kMaxTreeNodesPerByte * blob.payload.size());
        for (const Vec3& d : golden_ratio_points(20)) {
          float v[3];
          decoded->model->eval(d, v);
        }
        CHECK(encode_blob(*decoded->model) == format::write_blob(blob));
      }
      if (levels == 12) CHECK(refused > 0);  // all-ones streams ask for ever more nodes
    }
  }
}

namespace {

EncodeResult encode_map(const SphericalImage& image, const std::string& spec, size_t budget, Precision precision) {
  EncodeOptions o;
  o.spec = spec;
  o.context.budget = budget;
  o.context.precision = precision;
  o.fit.threads = 2;
  o.measure = false;  // RMSE only, below (SSIM of a 1024 x 512 map costs seconds)
  auto r = encode_image(image, o);
  INFO(spec << " at " << budget << " bytes, " << to_string(precision) << ": " << (r.ok() ? "" : r.status().message()));
  REQUIRE(r.ok());
  return std::move(r.value());
}

// RMSE at the input's pixel centres, over every channel (what sphc's metrics report).
double rmse_at_pixels(const Model& model, const Target& target) {
  double sum = 0;
  for (size_t s = 0; s < target.size(); ++s) {
    float v[4];
    model.eval(target.direction(s), v);
    for (int c = 0; c < target.channels(); ++c) sum += (v[c] - target.value(s)[c]) * double(v[c] - target.value(s)[c]);
  }
  return std::sqrt(sum / (static_cast<double>(target.size()) * target.channels()));
}

void check_half_bytes(const SphericalImage& image, const std::string& name, const std::vector<size_t>& budgets) {
  const Target target(image, Domain::kSphere);
  for (const char* spec : {"haar", "wavelet-linear"}) {
    for (size_t budget : budgets) {
      const EncodeResult f32 = encode_map(image, spec, budget, Precision::kF32);
      const EncodeResult q = encode_map(image, spec, budget / 2, Precision::kQuantized);
      const double f32_rmse = rmse_at_pixels(*f32.model, target), q_rmse = rmse_at_pixels(*q.model, target);
      INFO(name << " " << spec << ": f32 at " << budget << " bytes rmse " << f32_rmse << ", q at " << q.blob.size()
                << " bytes rmse " << q_rmse);
      CHECK(q.blob.size() <= budget / 2);
      CHECK(q_rmse <= f32_rmse);
    }
  }
}

}  // namespace

TEST_CASE("quantized tree reaches the float32 error in at most half the bytes (sample map)", "[wavelet][quantized]") {
  check_half_bytes(testing::apartment_sample(), "apartment", {1024, 8192});
}

TEST_CASE("quantized tree reaches the float32 error in at most half the bytes (HDR data)", "[wavelet][quantized][data]") {
  const std::string path = std::string(SPHC_SOURCE_DIR) + "/../shared/data/hdr/blender-sunrise.exr";
  if (!std::filesystem::exists(path)) {
    WARN("skipped: " << path << " is absent");
    return;
  }
  auto read = read_spherical_image(path, {});
  REQUIRE(read.ok());
  check_half_bytes(read->image, "blender-sunrise", {2048, 8192});
}

}  // namespace sphc
