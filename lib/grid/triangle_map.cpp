// Tetrahedral and icosahedral maps (survey Sec. 3.5, Listing 5): the faces of a Platonic solid,
// each subdivided into n^2 triangles, directions mapped by gnomonic (central) projection onto
// the faces. Values live on the grid vertices; vertices shared by faces are stored once:
//   [0, V)                            the solid's vertices                (VERTEX_OFFSETS)
//   [V, V + E (n - 1))                n - 1 vertices per edge, ordered from the edge's
//                                     lower-numbered end (EDGE_OFFSETS, EDGE_DIR)
//   [V + E (n - 1), + F (n-1)(n-2)/2) the interior vertices of each face
// Total F (n^2 - 1) / 2 + V, the survey's formula (it checks: 10 n^2 + 2 for the icosahedron,
// 2 n^2 + 2 for the tetrahedron, by Euler's formula). Reconstruction is linear (barycentric) on
// each small triangle, so it is continuous everywhere: neighbouring faces share the values on
// their common edge, and both interpolate them linearly along it.
// Face-local grid (Fig. 7c): corner 0 at (x, y) = (0, 0), corner 1 at (n, 0), corner 2 at (0, n);
// edge 0 is x = 0 (corners 0-2), edge 1 is y = 0 (0-1), edge 2 is x + y = n (1-2).
#include <algorithm>
#include <array>
#include <cmath>

#include "grid/grid_families.h"
#include "grid/grid_model.h"
#include "model/registry.h"

namespace sphc {
namespace {

constexpr int kMaxSubdivisions = 2048;

struct Polyhedron {
  std::vector<Vec3> vertices;                 // unit length
  std::vector<std::array<int, 3>> faces;      // counter-clockwise seen from outside
  std::vector<std::array<int, 3>> face_edges; // global edge of local edges 0, 1, 2
  std::vector<std::array<int, 2>> edges;      // (lower, higher) vertex ids
  // Per face: plane normal, plane distance, and the dual basis giving (alpha, beta).
  std::vector<Vec3> normals, dual_alpha, dual_beta;
  double plane_distance = 0;

  static Polyhedron make(std::vector<Vec3> raw) {
    Polyhedron p;
    double edge2 = 1e300;
    for (auto& v : raw) v = normalize(v);
    for (size_t i = 0; i < raw.size(); ++i) {
      for (size_t j = i + 1; j < raw.size(); ++j) edge2 = std::min(edge2, dot(raw[i] - raw[j], raw[i] - raw[j]));
    }
    p.vertices = raw;
    auto adjacent = [&](int i, int j) { return std::abs(dot(raw[i] - raw[j], raw[i] - raw[j]) - edge2) < 1e-9; };
    const int nv = static_cast<int>(raw.size());
    for (int i = 0; i < nv; ++i) {
      for (int j = i + 1; j < nv; ++j) {
        if (!adjacent(i, j)) continue;
        p.edges.push_back({i, j});
        for (int k = j + 1; k < nv; ++k) {
          if (!adjacent(i, k) || !adjacent(j, k)) continue;
          const bool outward = dot(cross(raw[j] - raw[i], raw[k] - raw[i]), raw[i] + raw[j] + raw[k]) > 0;
          p.faces.push_back(outward ? std::array<int, 3>{i, j, k} : std::array<int, 3>{i, k, j});
        }
      }
    }
    auto edge_of = [&](int a, int b) {
      const std::array<int, 2> key{std::min(a, b), std::max(a, b)};
      return static_cast<int>(std::find(p.edges.begin(), p.edges.end(), key) - p.edges.begin());
    };
    for (const auto& f : p.faces) {
      p.face_edges.push_back({edge_of(f[0], f[2]), edge_of(f[0], f[1]), edge_of(f[1], f[2])});
      const Vec3 &v0 = raw[f[0]], e1 = raw[f[1]] - v0, e2 = raw[f[2]] - v0;
      const Vec3 normal = normalize(cross(e1, e2));
      p.plane_distance = dot(v0, normal);
      // (alpha, beta) of a plane point q: the dual basis of (e1, e2) within the plane.
      const double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2), det = g11 * g22 - g12 * g12;
      p.normals.push_back(normal);
      p.dual_alpha.push_back((e1 * g22 - e2 * g12) / det);
      p.dual_beta.push_back((e2 * g11 - e1 * g12) / det);
    }
    return p;
  }
};

const Polyhedron& tetrahedron() {
  static const Polyhedron p = Polyhedron::make({{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}});
  return p;
}

const Polyhedron& icosahedron() {
  static const Polyhedron p = [] {
    const double g = (1 + std::sqrt(5.0)) / 2;
    std::vector<Vec3> v;
    for (double s : {-1.0, 1.0}) {
      for (double t : {-1.0, 1.0}) {
        v.emplace_back(0, s, t * g);
        v.emplace_back(s, t * g, 0);
        v.emplace_back(t * g, 0, s);
      }
    }
    return Polyhedron::make(v);
  }();
  return p;
}

// The chart grid of the face-grid points (X, Y) = (alpha, beta) n of each face t (chart t):
// patch (2 t + upper, x, y) is the lower (fx + fy <= 1) or upper triangle of cell (x, y), cells
// x, y >= 0 with x + y <= n - 1, the last cell of each row (x + y = n - 1) lower only.
class FaceGrid final : public ChartGrid {
 public:
  explicit FaceGrid(int n) : n_(n) {}
  Shape shape() const override { return Shape::kTriangles; }
  int chart(const LocalPoint::Patch& p) const override { return p.chart / 2; }
  LocalPoint::Patch patch_at(int t, double X, double Y) const override {
    int x = std::clamp(static_cast<int>(std::floor(X)), 0, n_ - 1);
    const int y = std::clamp(static_cast<int>(std::floor(Y)), 0, n_ - 1);
    if (x + y > n_ - 1) x = n_ - 1 - y;  // beyond the far edge x + y = n: the row's last cell
    const bool upper = (X - x) + (Y - y) > 1 && x + y <= n_ - 2;
    return {2 * t + (upper ? 1 : 0), x, y};
  }

 private:
  int n_;
};

class TriangleMapModel final : public GridModel {
 public:
  TriangleMapModel(ModelContext context, GridFit fit, int n, bool icosa)
      : GridModel(context, fit), n_(n), icosa_(icosa), solid_(icosa ? icosahedron() : tetrahedron()), grid_(n) {
    const int faces = static_cast<int>(solid_.faces.size());
    // Listing 5's lookup tables.
    for (int t = 0; t < faces; ++t) {
      const auto& f = solid_.faces[t];
      const auto& e = solid_.face_edges[t];
      for (int k = 0; k < 3; ++k) {
        vertex_offsets_.push_back(static_cast<uint32_t>(f[k]));
        edge_offsets_.push_back(static_cast<uint32_t>(solid_.vertices.size() + static_cast<size_t>(e[k]) * (n - 1)));
      }
      // Storage along an edge runs from its lower-numbered vertex: does the face's own direction
      // (increasing y on edge 0, increasing x on edges 1 and 2) agree?
      edge_dir_.push_back(f[0] < f[2]);  // edge 0: corner 0 -> corner 2
      edge_dir_.push_back(f[0] < f[1]);  // edge 1: corner 0 -> corner 1
      edge_dir_.push_back(f[2] < f[1]);  // edge 2: corner 2 (x = 0) -> corner 1 (x = n)
    }
    interior_offset_ = solid_.vertices.size() + solid_.edges.size() * static_cast<size_t>(n - 1);
  }

  ModelKind kind() const override { return icosa_ ? ModelKind::kIcosa : ModelKind::kTetra; }
  std::string spec() const override {
    return std::string(icosa_ ? "icosa" : "tetra") + ":size=" + std::to_string(n_) + ",fit=" + fit_name();
  }
  size_t support_count() const override {
    return interior_offset_ + solid_.faces.size() * static_cast<size_t>(n_ - 1) * (n_ - 2) / 2;
  }

  // Listing 5's address() with its precedence and offset slips corrected (docs/errata.md).
  uint32_t address(int t, int x, int y) const {
    const int n = n_;
    if (x == 0 && y == 0) return vertex_offsets_[t * 3 + 0];
    if (x == n) return vertex_offsets_[t * 3 + 1];
    if (y == n) return vertex_offsets_[t * 3 + 2];
    if (x == 0) return edge_offsets_[t * 3 + 0] + (edge_dir_[t * 3 + 0] ? y - 1 : n - y - 1);
    if (y == 0) return edge_offsets_[t * 3 + 1] + (edge_dir_[t * 3 + 1] ? x - 1 : n - x - 1);
    if (x + y == n) return edge_offsets_[t * 3 + 2] + (edge_dir_[t * 3 + 2] ? x - 1 : y - 1);
    const size_t yy = static_cast<size_t>(n - y - 2), xx = static_cast<size_t>(x - 1);
    return static_cast<uint32_t>(interior_offset_ + static_cast<size_t>(t) * (n - 2) * (n - 1) / 2 +
                                 yy * (yy + 1) / 2 + xx);
  }

  // The face the ray through d meets first, and d's barycentric (alpha, beta) on it.
  int face_of(const Vec3& d, double* alpha, double* beta) const {
    int best = 0;
    double best_dot = -2;
    for (size_t t = 0; t < solid_.faces.size(); ++t) {
      const double c = dot(d, solid_.normals[t]);
      if (c > best_dot) {
        best_dot = c;
        best = static_cast<int>(t);
      }
    }
    const Vec3 q = d * (solid_.plane_distance / best_dot) - solid_.vertices[solid_.faces[best][0]];
    double a = std::max(0.0, dot(q, solid_.dual_alpha[best])), b = std::max(0.0, dot(q, solid_.dual_beta[best]));
    if (a + b > 1) {
      const double s = 1 / (a + b);
      a *= s;
      b *= s;
    }
    *alpha = a;
    *beta = b;
    return best;
  }

  // The small triangle of a local point: face t, its three grid vertices and barycentric weights.
  struct Corners {
    int t;
    int x[3], y[3];
    double w[3];
  };
  static Corners corners(const LocalPoint& p) {
    const int t = p.patch.chart / 2, x = p.patch.i, y = p.patch.j;
    const double s = p.fx, u = p.fy;
    if (p.patch.chart % 2) return {t, {x + 1, x + 1, x}, {y + 1, y, y + 1}, {s + u - 1, 1 - u, 1 - s}};
    return {t, {x, x + 1, x}, {y, y, y + 1}, {1 - s - u, s, u}};
  }

  // Patches (2 t + upper, x, y): the lower or upper small triangle of cell (x, y) of face t
  // (FaceGrid), with (fx, fy) = (X - x, Y - y) for the face-grid point (X, Y) = (alpha, beta) n;
  // the barycentric weights are affine in them.
  bool local_point(const Vec3& d, LocalPoint* out) const override {
    double alpha, beta;
    const int t = face_of(d, &alpha, &beta);
    const double X = alpha * n_, Y = beta * n_;
    const LocalPoint::Patch patch = grid_.patch_at(t, X, Y);
    const double s = X - patch.i, u = Y - patch.j;
    // A point past the far edge x + y = n (by rounding) is put back on it.
    *out = {patch, s, patch.chart % 2 ? u : std::min(u, 1 - s)};
    return true;
  }
  const ChartGrid* chart_grid() const override { return &grid_; }
  int local_taps(const LocalPoint& p, Tap* out) const override {
    const Corners c = corners(p);
    for (int k = 0; k < 3; ++k) out[k] = Tap{address(c.t, c.x[k], c.y[k]), c.w[k]};
    return 3;
  }
  int taps(const Vec3& d, Tap* out) const override {
    LocalPoint p;
    local_point(d, &p);
    return local_taps(p, out);
  }
  // The largest tap with one address() instead of three.
  uint32_t cell(const Vec3& d) const override {
    LocalPoint p;
    local_point(d, &p);
    const Corners c = corners(p);
    const int k = c.w[1] > c.w[0] ? (c.w[2] > c.w[1] ? 2 : 1) : (c.w[2] > c.w[0] ? 2 : 0);
    return address(c.t, c.x[k], c.y[k]);
  }

  Vec3 grid_point(int t, double x, double y) const {
    const auto& f = solid_.faces[t];
    const Vec3& v0 = solid_.vertices[f[0]];
    return normalize(v0 + (solid_.vertices[f[1]] - v0) * (x / n_) + (solid_.vertices[f[2]] - v0) * (y / n_));
  }

  Vec3 support_direction(size_t index) const override {
    const size_t nv = solid_.vertices.size();
    if (index < nv) return solid_.vertices[index];
    if (index < interior_offset_) {
      const size_t e = (index - nv) / (n_ - 1), k = (index - nv) % (n_ - 1);
      const Vec3 &a = solid_.vertices[solid_.edges[e][0]], &b = solid_.vertices[solid_.edges[e][1]];
      return normalize(a + (b - a) * (static_cast<double>(k + 1) / n_));
    }
    const size_t per_face = static_cast<size_t>(n_ - 1) * (n_ - 2) / 2;
    const size_t local = index - interior_offset_;
    const int t = static_cast<int>(local / per_face);
    const size_t l = local % per_face;
    size_t yy = static_cast<size_t>((std::sqrt(8.0 * l + 1) - 1) / 2);
    while (yy * (yy + 1) / 2 > l) --yy;
    while ((yy + 1) * (yy + 2) / 2 <= l) ++yy;
    const size_t xx = l - yy * (yy + 1) / 2;
    return grid_point(t, static_cast<double>(xx + 1), static_cast<double>(n_ - 2 - static_cast<int>(yy)));
  }

  void write_config(format::ByteWriter& w) const override { w.varint(static_cast<uint64_t>(n_)); }

  // The limit of the small triangles' solid angle over their mean (survey Sec. 2.2): the
  // gnomonic density h |e1 x e2| / |q|^3 on the face, over the mean 4pi / F per half unit of
  // (alpha, beta) area; sampled on a 512-step barycentric grid including edges and corners.
  std::vector<double> area_deviation() const {
    const auto& f = solid_.faces[0];
    const Vec3 &v0 = solid_.vertices[f[0]], e1 = solid_.vertices[f[1]] - v0, e2 = solid_.vertices[f[2]] - v0;
    const double mean = kFourPi / static_cast<double>(solid_.faces.size()) / 0.5;
    const double scale = solid_.plane_distance * length(cross(e1, e2));
    const int m = 512;
    double lo = 1e300, hi = 0;
    for (int b = 0; b <= m; ++b) {
      for (int a = 0; a + b <= m; ++a) {
        const double q = length(v0 + e1 * (static_cast<double>(a) / m) + e2 * (static_cast<double>(b) / m));
        const double ratio = scale / (q * q * q) / mean;
        lo = std::min(lo, ratio);
        hi = std::max(hi, ratio);
      }
    }
    return {lo, hi};
  }

  nlohmann::json describe() const override {
    auto j = GridModel::describe();
    j["subdivisions"] = n_;
    j["faces"] = solid_.faces.size();
    j["area_deviation"] = area_deviation();
    j["area_deviation_resolution"] = "limit: gnomonic density on a 512-step barycentric grid";
    return j;
  }

  int subdivisions() const { return n_; }

 private:
  int n_;
  bool icosa_;
  const Polyhedron& solid_;
  std::vector<uint32_t> vertex_offsets_, edge_offsets_;
  std::vector<bool> edge_dir_;
  size_t interior_offset_ = 0;
  FaceGrid grid_;
};

ModelFamily triangle_family(bool icosa) {
  ModelFamily f;
  f.name = icosa ? "icosa" : "tetra";
  f.kind = icosa ? ModelKind::kIcosa : ModelKind::kTetra;
  f.summary = std::string(icosa ? "icosahedral" : "tetrahedral") +
              " map: n subdivisions per face, values on shared grid vertices, barycentric interpolation";
  f.section = "3.5";
  f.params = {{"size", "n: subdivisions per face edge (default: the largest that fits the budget)", "", {}},
              grid_fit_param()};
  f.domains = {Domain::kSphere};
  const std::string name = f.name;
  f.create = [icosa, name](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const auto size = params.get_int("size", 1, kMaxSubdivisions);
    const GridFit fit = read_grid_fit(params);
    if (size) return std::unique_ptr<Model>(std::make_unique<TriangleMapModel>(context, fit, static_cast<int>(*size), icosa));
    if (params.has("size")) return Status::Invalid(name + ": bad size");
    if (context.budget == 0) return Status::Invalid(name + ": give a byte budget (-b) or size=N");
    return largest_within_budget(name, 1, kMaxSubdivisions, context.budget,
                                 [&](int n) { return std::make_unique<TriangleMapModel>(context, fit, n, icosa); });
  };
  f.decode = [icosa, name](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const uint64_t size = config.varint();
    if (!config.ok()) return config.status();
    if (size < 1 || size > kMaxSubdivisions) {
      return Status::Corrupt(name + ": subdivisions " + std::to_string(size) + " out of range [1, " +
                             std::to_string(kMaxSubdivisions) + "]");
    }
    return std::unique_ptr<Model>(
        std::make_unique<TriangleMapModel>(context, GridFit::kArea, static_cast<int>(size), icosa));
  };
  return f;
}

}  // namespace

ModelFamily tetra_family() { return triangle_family(false); }
ModelFamily icosa_family() { return triangle_family(true); }

}  // namespace sphc
