// The cube map (survey Sec. 3.2): six n x n faces, seamless bilinear reconstruction.
// Storage: 6 n^2 values per channel in the order of image/cube_geometry.h.
#include <cmath>

#include "grid/grid_model.h"
#include "grid/grid_families.h"
#include "image/cube_geometry.h"
#include "model/registry.h"

namespace sphc {
namespace {

class CubeModel final : public GridModel {
 public:
  CubeModel(ModelContext context, GridFit fit, int size) : GridModel(context, fit), size_(size) {}

  ModelKind kind() const override { return ModelKind::kCube; }
  std::string spec() const override { return "cube:size=" + std::to_string(size_) + ",fit=" + fit_name(); }
  size_t support_count() const override { return 6ull * size_ * size_; }
  int taps(const Vec3& d, Tap* out) const override { return cube_bilinear_taps(size_, d, out); }
  bool local_point(const Vec3& d, LocalPoint* p) const override {
    *p = cube_local_point(size_, d);
    return true;
  }
  int local_taps(const LocalPoint& p, Tap* out) const override { return cube_local_taps(size_, p, out); }
  // cube_bilinear_taps' largest tap without resolving the taps beyond the face edges.
  uint32_t cell(const Vec3& d) const override {
    const CubeCoord c = cube_coord(d);
    const double x = c.u * size_ - 0.5, y = c.v * size_ - 0.5;
    const int i0 = static_cast<int>(std::floor(x)), j0 = static_cast<int>(std::floor(y));
    const int i = x - i0 > 0.5 ? i0 + 1 : i0, j = y - j0 > 0.5 ? j0 + 1 : j0;
    if (i < 0 || j < 0 || i >= size_ || j >= size_) return GridModel::cell(d);
    return static_cast<uint32_t>((static_cast<size_t>(c.face) * size_ + j) * size_ + i);
  }
  Vec3 support_direction(size_t index) const override {
    const size_t per_face = static_cast<size_t>(size_) * size_;
    const int face = static_cast<int>(index / per_face);
    const int j = static_cast<int>(index % per_face / size_), i = static_cast<int>(index % size_);
    return cube_direction(face, (i + 0.5) / size_, (j + 0.5) / size_);
  }
  void write_config(format::ByteWriter& w) const override { w.varint(static_cast<uint64_t>(size_)); }
  nlohmann::json describe() const override {
    auto j = GridModel::describe();
    j["face_size"] = size_;
    // Survey Sec. 3.2: A+-[2/(sqrt(3) pi), 6/pi] in the limit; exact at this resolution here.
    j["area_deviation"] = area_deviation();
    return j;
  }

 private:
  std::vector<double> area_deviation() const {
    const double mean = kFourPi / static_cast<double>(support_count());
    double lo = 1e300, hi = 0;
    for (int j = 0; j < size_; ++j) {
      for (int i = 0; i < size_; ++i) {
        const double a = cube_texel_solid_angle(size_, i, j) / mean;
        lo = std::min(lo, a);
        hi = std::max(hi, a);
      }
    }
    return {lo, hi};
  }
  int size_;
};

constexpr int kMaxCubeSize = 4096;

}  // namespace

ModelFamily cube_family() {
  ModelFamily f;
  f.name = "cube";
  f.kind = ModelKind::kCube;
  f.summary = "cube map, six n x n faces, seamless bilinear interpolation";
  f.section = "3.2";
  f.params = {{"size", "face size n in texels (default: the largest that fits the budget)", "", {}}, grid_fit_param()};
  f.domains = {Domain::kSphere};
  set_sized_grid_factory(f, kMaxCubeSize, "face size", [](const ModelContext& context, GridFit fit, int n) {
    return std::unique_ptr<Model>(std::make_unique<CubeModel>(context, fit, n));
  });
  return f;
}

}  // namespace sphc
