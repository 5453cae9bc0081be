// `wavelet2d:map=octa|cube|healpix,basis=haar|cdf53|cdf97`: a standard 2D wavelet transform on
// the charts of a grid mapping (survey Sec. 3.8, last paragraph), sparsified to the budget.
//
// Fit: the mapping's own grid model (grid/, `fit=area`) resamples the target onto n x n
// charts (octa: 1, cube: 6, healpix: 12 base faces, indexed by (ix, iy)); each chart is
// transformed (wavelet/lifting.h, log2 n octaves); the coefficients that remove the most
// squared error per byte are kept. Every kept coefficient costs the same values and a gap
// varint of the significance list, so the best set is the K largest by synthesis energy
// (coefficient^2 times its subband's synthesis norm^2), K the largest that fits.
// Decode: the kept coefficients are inverse-transformed into the grid model's texels once, and
// lookups are that grid's seamless bilinear interpolation, O(1). A chart border is continuous
// in the reconstruction's interpolation; the transform itself uses symmetric extension per
// chart, so truncated cdf53/cdf97 coefficients do not see across chart borders.
//
// Payload: varint K; K varints, the first the index (chart * n^2 + iy * n + ix) of the first
// kept coefficient, then index - previous - 1; then K x channels values (f32 or f16).
#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "format/blob.h"
#include "grid/grid_families.h"
#include "grid/grid_model.h"
#include "wavelet/coefficient_tree.h"
#include "wavelet/lifting.h"
#include "wavelet/wavelet_families.h"

namespace sphc {
namespace {

enum class ChartMap : uint8_t { kOcta = 0, kCube = 1, kHealpix = 2 };
const std::vector<std::string> kMapNames = {"octa", "cube", "healpix"};
const std::vector<std::string> kBasisNames = {"haar", "cdf53", "cdf97"};
// Decoding allocates the dense texel grid: at most this many texels, whatever the blob says.
constexpr size_t kMaxTexels = size_t{1} << 20;

int chart_count(ChartMap map) { return map == ChartMap::kOcta ? 1 : map == ChartMap::kCube ? 6 : 12; }

class Wavelet2dModel final : public Model {
 public:
  Wavelet2dModel(ModelContext context, ChartMap map, WaveletBasis basis, int size)
      : Model(context), map_(map), basis_(basis), size_(size) {}

  ModelKind kind() const override { return ModelKind::kWavelet2d; }
  std::string spec() const override {
    return "wavelet2d:map=" + kMapNames[static_cast<int>(map_)] + ",basis=" + std::string(to_string(basis_)) +
           (size_ == 0 ? "" : ",size=" + std::to_string(size_));
  }
  void write_config(format::ByteWriter& w) const override {
    w.u8(static_cast<uint8_t>(map_));
    w.u8(static_cast<uint8_t>(basis_));
    w.varint(static_cast<uint64_t>(size_));
  }
  void write_payload(format::ByteWriter& w) const override { write_coefficients(w, index_, values_); }
  Status read_payload(format::ByteReader& r) override;
  Status fit(const Target& target, const FitOptions& options, FitSummary* summary) override;
  void eval(const Vec3& d, float* out) const override {
    if (!grid_) {
      std::fill(out, out + channels(), 0.0f);
      return;
    }
    grid_->eval(d, out);
  }
  nlohmann::json describe() const override {
    return {{"map", kMapNames[static_cast<int>(map_)]}, {"basis", to_string(basis_)}, {"size", size_},
            {"kept_coefficients", index_.size()},
            {"total_coefficients", static_cast<size_t>(chart_count(map_)) * size_ * size_}};
  }

 private:
  int levels() const { return std::countr_zero(static_cast<unsigned>(size_)); }
  size_t coefficient_count() const { return static_cast<size_t>(chart_count(map_)) * size_ * size_; }
  // The grid model's support index of chart texel (chart, ix, iy).
  size_t support_index(int chart, int ix, int iy) const {
    if (map_ == ChartMap::kHealpix) return healpix_xyf_to_ring(size_, ix, iy, chart);
    return (static_cast<size_t>(chart) * size_ + iy) * size_ + ix;
  }
  Result<std::unique_ptr<Model>> make_grid() const;
  void write_coefficients(format::ByteWriter& w, const std::vector<uint32_t>& index, const std::vector<float>& values) const;
  size_t coefficient_bytes(const std::vector<uint32_t>& sorted_index) const;
  // Inverse transform of the kept coefficients into grid_'s texels.
  void reconstruct();

  ChartMap map_;
  WaveletBasis basis_;
  int size_;                     // n, a power of two; 0 until fit resolves it
  std::vector<uint32_t> index_;  // kept coefficients, increasing
  std::vector<float> values_;    // channels per kept coefficient (as stored: f16-rounded if f16)
  std::unique_ptr<Model> grid_;
};

Result<std::unique_ptr<Model>> Wavelet2dModel::make_grid() const {
  ModelContext inner = context();
  inner.budget = 0;
  inner.precision = Precision::kF32;
  const std::string n = std::to_string(size_);
  const std::string spec = map_ == ChartMap::kOcta   ? "octa:size=" + n + ",fit=area"
                           : map_ == ChartMap::kCube ? "cube:size=" + n + ",fit=area"
                                                     : "healpix:nside=" + n + ",fit=area";
  auto grid = Registry::instance().create(spec, inner);
  if (!grid.ok()) return grid.status();
  if (dynamic_cast<GridModel*>(grid.value().get()) == nullptr) return Status::Invalid(spec + " is not a grid model");
  return std::move(grid.value());
}

void Wavelet2dModel::write_coefficients(format::ByteWriter& w, const std::vector<uint32_t>& index,
                                        const std::vector<float>& values) const {
  w.varint(index.size());
  for (size_t k = 0; k < index.size(); ++k) w.varint(k == 0 ? index[0] : index[k] - index[k - 1] - 1);
  for (float v : values) w.value(v, context().precision);
}

size_t Wavelet2dModel::coefficient_bytes(const std::vector<uint32_t>& index) const {
  size_t bytes = format::varint_size(index.size());
  for (size_t k = 0; k < index.size(); ++k) bytes += format::varint_size(k == 0 ? index[0] : index[k] - index[k - 1] - 1);
  return bytes + index.size() * channels() * format::bytes_per_value(context().precision);
}

void Wavelet2dModel::reconstruct() {
  const int n = size_, c = channels();
  auto& texels = dynamic_cast<GridModel&>(*grid_).values();
  texels.assign(coefficient_count() * c, 0.0f);
  const size_t per_chart = static_cast<size_t>(n) * n;
  std::vector<double> plane(per_chart);
  size_t cursor = 0;  // first kept coefficient of the current chart
  for (int chart = 0; chart < chart_count(map_); ++chart) {
    const size_t begin = chart * per_chart, end = begin + per_chart;
    size_t stop = cursor;
    while (stop < index_.size() && index_[stop] < end) ++stop;
    for (int ch = 0; ch < c; ++ch) {
      std::fill(plane.begin(), plane.end(), 0.0);
      for (size_t k = cursor; k < stop; ++k) plane[index_[k] - begin] = values_[k * c + ch];
      inverse_2d(basis_, plane.data(), n, levels());
      for (int iy = 0; iy < n; ++iy) {
        for (int ix = 0; ix < n; ++ix) {
          texels[support_index(chart, ix, iy) * c + ch] = static_cast<float>(plane[static_cast<size_t>(iy) * n + ix]);
        }
      }
    }
    cursor = stop;
  }
}

Status Wavelet2dModel::fit(const Target& target, const FitOptions& options, FitSummary* summary) {
  if (target.channels() != channels()) return Status::Invalid("target has a different channel count than the model");
  if (size_ == 0) {
    // The finest chart grid with no more texels than samples (the input's resolution).
    size_ = 1;
    while (static_cast<size_t>(chart_count(map_)) * (2 * size_) * (2 * size_) <= std::min(target.size(), kMaxTexels)) {
      size_ *= 2;
    }
  }
  auto grid = make_grid();
  if (!grid.ok()) return grid.status();
  grid_ = std::move(grid.value());
  SPHC_RETURN_IF_ERROR(grid_->fit(target, options, nullptr));
  const auto& texels = dynamic_cast<GridModel&>(*grid_).values();
  const int n = size_, c = channels();
  const size_t per_chart = static_cast<size_t>(n) * n, total = coefficient_count();
  std::vector<double> coefficients(total * c);  // coefficient-major, channels interleaved
  std::vector<double> plane(per_chart);
  for (int chart = 0; chart < chart_count(map_); ++chart) {
    for (int ch = 0; ch < c; ++ch) {
      for (int iy = 0; iy < n; ++iy) {
        for (int ix = 0; ix < n; ++ix) plane[static_cast<size_t>(iy) * n + ix] = texels[support_index(chart, ix, iy) * c + ch];
      }
      forward_2d(basis_, plane.data(), n, levels());
      for (size_t t = 0; t < per_chart; ++t) coefficients[(chart * per_chart + t) * c + ch] = plane[t];
    }
  }
  // Rank by the squared error a coefficient removes (its synthesis energy); ties by index.
  const std::vector<double> weight = subband_energy_weights(basis_, n, levels());
  std::vector<double> energy(total);
  for (size_t i = 0; i < total; ++i) {
    const size_t t = i % per_chart;
    double e = 0;
    for (int ch = 0; ch < c; ++ch) e += coefficients[i * c + ch] * coefficients[i * c + ch];
    energy[i] = e * weight[subband_of(n, levels(), static_cast<int>(t % n), static_cast<int>(t / n))];
  }
  std::vector<uint32_t> order(total);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return energy[a] > energy[b]; });
  auto top = [&](size_t k) {
    std::vector<uint32_t> chosen(order.begin(), order.begin() + k);
    std::sort(chosen.begin(), chosen.end());
    return chosen;
  };
  size_t keep = total;
  if (context().budget != 0) {
    format::ByteWriter config;
    write_config(config);
    auto fits = [&](size_t k) { return format::blob_size(config.size(), coefficient_bytes(top(k))) <= context().budget; };
    // Bytes grow with K (a split gap never costs fewer varint bytes), so bisect.
    size_t good = 0, bad = total + 1;
    if (fits(total)) good = total;
    while (bad - good > 1 && good != total) {
      const size_t mid = good + (bad - good) / 2;
      if (fits(mid)) good = mid;
      else bad = mid;
    }
    keep = good;
  }
  index_ = top(keep);
  values_.resize(index_.size() * c);
  for (size_t k = 0; k < index_.size(); ++k) {
    for (int ch = 0; ch < c; ++ch) {
      const float v = static_cast<float>(coefficients[static_cast<size_t>(index_[k]) * c + ch]);
      // Keep in memory what the blob stores, so the model and its decoded blob agree.
      values_[k * c + ch] = format::stored_value(v, context().precision);
    }
  }
  reconstruct();
  if (summary) {
    summary->method = "grid area fit + " + std::string(to_string(basis_)) + " transform + largest coefficients";
    summary->termination = "converged";
    summary->notes.push_back("kept " + std::to_string(index_.size()) + " of " + std::to_string(total) + " coefficients");
  }
  return Status::Ok();
}

Status Wavelet2dModel::read_payload(format::ByteReader& r) {
  const uint64_t count = r.varint();
  if (!r.ok()) return r.status();
  const size_t total = coefficient_count();
  if (count > total) {
    return Status::Corrupt("wavelet2d: " + std::to_string(count) + " coefficients announced, the charts have " +
                           std::to_string(total));
  }
  const size_t unit = 1 + static_cast<size_t>(channels()) * format::bytes_per_value(context().precision);
  if (!r.remaining_at_least(count, unit, "wavelet2d coefficients")) return r.status();
  index_.assign(count, 0);
  uint64_t next = 0;
  for (size_t k = 0; k < count; ++k) {
    const uint64_t position = next + r.varint();
    if (!r.ok()) return r.status();
    if (position >= total) {
      return Status::Corrupt("wavelet2d: coefficient index " + std::to_string(position) + " beyond the " +
                             std::to_string(total) + " coefficients");
    }
    index_[k] = static_cast<uint32_t>(position);
    next = position + 1;
  }
  values_.assign(count * channels(), 0.0f);
  for (float& v : values_) {
    v = r.value(context().precision);
    if (r.ok() && !std::isfinite(v)) return Status::Corrupt("wavelet2d: a coefficient is not finite");
  }
  if (!r.ok()) return r.status();
  auto grid = make_grid();
  if (!grid.ok()) return Status::Corrupt("wavelet2d: " + grid.status().message());
  grid_ = std::move(grid.value());
  reconstruct();
  return Status::Ok();
}

}  // namespace

ModelFamily wavelet2d_family() {
  ModelFamily f;
  f.name = "wavelet2d";
  f.kind = ModelKind::kWavelet2d;
  f.summary = "2D wavelet transform on the charts of a grid mapping, largest coefficients kept";
  f.section = "3.8";
  f.params = {{"map", "the grid mapping whose charts are transformed", "cube", kMapNames},
              {"basis", "wavelet basis: Haar, LeGall 5/3 or CDF 9/7 (lifting, symmetric extension)", "cdf97", kBasisNames},
              {"size", "chart size n, a power of two (default: from the input's resolution)", "", {}}};
  f.domains = {Domain::kSphere};
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const auto map = params.get_choice("map", kMapNames);
    const auto basis = params.get_choice("basis", kBasisNames);
    const auto size = params.get_int("size", 1, 1024);
    if (params.has("size") && !size) return Status::Invalid("wavelet2d: bad size");
    const ChartMap m = static_cast<ChartMap>(
        std::find(kMapNames.begin(), kMapNames.end(), map.value_or("cube")) - kMapNames.begin());
    const WaveletBasis b = static_cast<WaveletBasis>(
        std::find(kBasisNames.begin(), kBasisNames.end(), basis.value_or("cdf97")) - kBasisNames.begin());
    if (size) {
      if (!std::has_single_bit(static_cast<unsigned>(*size))) {
        return Status::Invalid("wavelet2d: size " + std::to_string(*size) + " is not a power of two");
      }
      if (static_cast<size_t>(chart_count(m)) * (*size) * (*size) > kMaxTexels) {
        return Status::Invalid("wavelet2d: size " + std::to_string(*size) + " gives more than " +
                               std::to_string(kMaxTexels) + " texels");
      }
    }
    return std::unique_ptr<Model>(std::make_unique<Wavelet2dModel>(context, m, b, size ? static_cast<int>(*size) : 0));
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const uint8_t map = config.u8(), basis = config.u8();
    const uint64_t size = config.varint();
    if (!config.ok()) return config.status();
    if (map > 2) return Status::Corrupt("wavelet2d: map " + std::to_string(map) + " is not 0 (octa), 1 (cube) or 2 (healpix)");
    if (basis > 2) return Status::Corrupt("wavelet2d: basis " + std::to_string(basis) + " is not 0, 1 or 2");
    if (size < 1 || size > 1024 || !std::has_single_bit(size) ||
        static_cast<size_t>(chart_count(static_cast<ChartMap>(map))) * size * size > kMaxTexels) {
      return Status::Corrupt("wavelet2d: chart size " + std::to_string(size) +
                             " is not a power of two with at most 2^20 texels in all charts");
    }
    return std::unique_ptr<Model>(std::make_unique<Wavelet2dModel>(context, static_cast<ChartMap>(map),
                                                                   static_cast<WaveletBasis>(basis), static_cast<int>(size)));
  };
  return f;
}

}  // namespace sphc
