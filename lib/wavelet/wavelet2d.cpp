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
// Payload (f32, f16): varint K; K varints, the first the index (chart * n^2 + iy * n + ix) of
// the first kept coefficient, then index - previous - 1; then K x channels values.
// Payload (q, quantized): every coefficient is quantized with one step per subband, step /
// sqrt(synthesis energy of the subband), so that each subband adds the same squared error per
// unit of step (the equal-slope condition of transform coding; the transform is close to
// orthogonal); RGB is first turned into the orthonormal opponent space of core/colour.h. The
// payload is the u16 step code (format/quantizer.h) and the range-coded planes of
// wavelet/subband_coder.h. The encoder picks the finest step whose blob fits the budget, so
// the blob keeps the input's full resolution and the budget decides only the precision, as far
// as the payload pays for the chart (kTexelsPerPayloadByte below).
#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "core/colour.h"
#include "format/blob.h"
#include "format/quantizer.h"
#include "grid/grid_families.h"
#include "grid/grid_model.h"
#include "wavelet/coefficient_tree.h"
#include "wavelet/lifting.h"
#include "wavelet/subband_coder.h"
#include "wavelet/wavelet_families.h"

namespace sphc {
namespace {

// polar: the 2n x n polar grid as two n x n charts (phi halves); its texel centres are the
// pixel centres of a 2n x n equirect input, so on such an input the transform sees the pixels
// themselves, without resampling (what an image codec sees). Its two pole values are not
// stored: each is the mean of its nearest texel row.
enum class ChartMap : uint8_t { kOcta = 0, kCube = 1, kHealpix = 2, kPolar = 3 };
const std::vector<std::string> kMapNames = {"octa", "cube", "healpix", "polar"};
const std::vector<std::string> kBasisNames = {"haar", "cdf53", "cdf97"};
// Decoding allocates the dense texel grid (and the planes of its inverse transform), so the
// texel count is bounded whatever the blob says. Float payloads: at most 2^20 texels (their
// coefficient count is in the payload, bounded by the bytes). Quantized payloads code a zero
// subband in a fraction of a bit, so a tiny payload could announce any chart: they may exceed
// 2^20 texels only as far as their payload pays for it, texels <= 2^20 + 256 * payload bytes,
// and never 6 * 2^20 (a cube of 1024^2 faces). The 2^20 floor keeps every blob of the first
// quantized encoders (capped at 2^20) decodable; the encoder obeys the same rule.
constexpr size_t kMaxTexels = size_t{1} << 20;
constexpr size_t kMaxQuantizedTexels = size_t{6} << 20;
constexpr size_t kTexelsPerPayloadByte = 256;
size_t quantized_texel_limit(size_t payload_bytes) {
  return std::min(kMaxQuantizedTexels, kMaxTexels + kTexelsPerPayloadByte * std::min(payload_bytes, kMaxQuantizedTexels));
}
size_t texel_limit(Precision precision) {
  return precision == Precision::kQuantized ? kMaxQuantizedTexels : kMaxTexels;
}

int chart_count(ChartMap map) {
  switch (map) {
    case ChartMap::kOcta: return 1;
    case ChartMap::kCube: return 6;
    case ChartMap::kHealpix: return 12;
    case ChartMap::kPolar: return 2;
  }
  return 1;
}

class Wavelet2dModel final : public Model {
 public:
  Wavelet2dModel(ModelContext context, ChartMap map, WaveletBasis basis, int size)
      : Model(context), map_(map), basis_(basis), size_(size) {}

  ModelKind kind() const override { return ModelKind::kWavelet2d; }
  // Version 2 added the polar map, version 3 quantized charts beyond 2^20 texels, version 4
  // the neighbourhood contexts of quantized payloads (subband_coder.h); a blob writes the
  // lowest version that decodes it, for older decoders.
  uint8_t model_version() const override {
    if (quantized() && subband_contexts() == SubbandContexts::kNeighbourhood) return 4;
    return coefficient_count() > kMaxTexels ? 3 : map_ == ChartMap::kPolar ? 2 : 1;
  }
  std::string spec() const override {
    return "wavelet2d:map=" + kMapNames[static_cast<int>(map_)] + ",basis=" + std::string(to_string(basis_)) +
           (size_ == 0 ? "" : ",size=" + std::to_string(size_));
  }
  void write_config(format::ByteWriter& w) const override {
    w.u8(static_cast<uint8_t>(map_));
    w.u8(static_cast<uint8_t>(basis_));
    w.varint(static_cast<uint64_t>(size_));
  }
  void write_payload(format::ByteWriter& w) const override {
    if (quantized()) {
      w.u16(step_code_);
      w.append(coded_);
    } else {
      write_coefficients(w, index_, values_);
    }
  }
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
    nlohmann::json j{{"map", kMapNames[static_cast<int>(map_)]}, {"basis", to_string(basis_)}, {"size", size_},
                     {"total_coefficients", static_cast<size_t>(chart_count(map_)) * size_ * size_}};
    if (quantized()) {
      j["step"] = format::step_from_code(step_code_);
      j["nonzero_coefficients"] = std::count_if(quantized_.begin(), quantized_.end(), [](int32_t q) { return q != 0; });
    } else {
      j["kept_coefficients"] = index_.size();
    }
    return j;
  }

 private:
  int levels() const { return std::countr_zero(static_cast<unsigned>(size_)); }
  size_t coefficient_count() const { return static_cast<size_t>(chart_count(map_)) * size_ * size_; }
  // The grid model's support index of chart texel (chart, ix, iy).
  size_t support_index(int chart, int ix, int iy) const {
    if (map_ == ChartMap::kHealpix) return healpix_xyf_to_ring(size_, ix, iy, chart);
    if (map_ == ChartMap::kPolar) return (static_cast<size_t>(iy) * 2 + chart) * size_ + ix;
    return (static_cast<size_t>(chart) * size_ + iy) * size_ + ix;
  }
  Result<std::unique_ptr<Model>> make_grid() const;
  void write_coefficients(format::ByteWriter& w, const std::vector<uint32_t>& index, const std::vector<float>& values) const;
  size_t coefficient_bytes(const std::vector<uint32_t>& sorted_index) const;
  bool quantized() const { return context().precision == Precision::kQuantized; }
  // Inverse transform of the kept coefficients into grid_'s texels.
  void reconstruct();
  // Inverse transform of dense planes (chart-major, channel, n x n Mallat layout; opponent
  // colours when `opponent`) into grid_'s texels.
  void synthesize(std::vector<double> planes, bool opponent);

  // Quantized storage.
  int planes() const { return chart_count(map_) * channels(); }
  // Quantized blobs of versions 1-3 were coded with the parent contexts only.
  SubbandContexts subband_contexts() const {
    const uint8_t version = context().blob_model_version;
    return version != 0 && version < 4 ? SubbandContexts::kParent : SubbandContexts::kNeighbourhood;
  }
  SubbandLayout subband_layout() const { return {planes(), size_, levels(), subband_contexts()}; }
  bool opponent() const { return channels() == 3; }
  std::vector<uint8_t> plane_classes() const;
  // Per coefficient position in a chart: the step multiplier 1 / sqrt(subband energy),
  // computed once per size (the energies cost an inverse transform per subband).
  const std::vector<double>& step_scales() const;
  void quantize(const std::vector<double>& planes, uint16_t code, std::vector<int32_t>& out) const;
  std::vector<double> dequantize() const;
  Status fit_quantized(const std::vector<double>& coefficients, FitSummary* summary);
  // fit at the resolved size_.
  Status fit_charts(const Target& target, const FitOptions& options, FitSummary* summary);

  ChartMap map_;
  WaveletBasis basis_;
  int size_;                     // n, a power of two; 0 until fit resolves it
  std::vector<uint32_t> index_;  // kept coefficients, increasing
  std::vector<float> values_;    // channels per kept coefficient (as stored: f16-rounded if f16)
  uint16_t step_code_ = 0;           // quantized: the base step
  std::vector<int32_t> quantized_;   // quantized: planes() x n^2, the decoder's view
  std::vector<uint8_t> coded_;       // quantized: range-coded quantized_
  mutable std::vector<double> step_scales_;
  std::unique_ptr<Model> grid_;
};

Result<std::unique_ptr<Model>> Wavelet2dModel::make_grid() const {
  ModelContext inner = context();
  inner.budget = 0;
  inner.precision = Precision::kF32;
  const std::string n = std::to_string(size_);
  const std::string spec = map_ == ChartMap::kOcta   ? "octa:size=" + n + ",fit=area"
                           : map_ == ChartMap::kCube ? "cube:size=" + n + ",fit=area"
                           : map_ == ChartMap::kPolar ? "polar:size=" + n + ",fit=area"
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
  const int c = channels();
  const size_t per_chart = static_cast<size_t>(size_) * size_;
  std::vector<double> planes(coefficient_count() * c, 0.0);
  for (size_t k = 0; k < index_.size(); ++k) {
    const size_t chart = index_[k] / per_chart, t = index_[k] % per_chart;
    for (int ch = 0; ch < c; ++ch) planes[(chart * c + ch) * per_chart + t] = values_[k * c + ch];
  }
  synthesize(std::move(planes), false);
}

void Wavelet2dModel::synthesize(std::vector<double> planes, bool opponent) {
  const int n = size_, c = channels();
  const size_t per_chart = static_cast<size_t>(n) * n;
  auto& grid = dynamic_cast<GridModel&>(*grid_);
  auto& texels = grid.values();
  texels.assign(grid.support_count() * c, 0.0f);
  for (int chart = 0; chart < chart_count(map_); ++chart) {
    double* first = planes.data() + static_cast<size_t>(chart) * c * per_chart;
    for (int ch = 0; ch < c; ++ch) inverse_2d(basis_, first + ch * per_chart, n, levels());
    for (int iy = 0; iy < n; ++iy) {
      for (int ix = 0; ix < n; ++ix) {
        const size_t t = static_cast<size_t>(iy) * n + ix;
        float* out = &texels[support_index(chart, ix, iy) * c];
        if (opponent) {
          double rgb[3];
          opponent_to_rgb(first[t], first[per_chart + t], first[2 * per_chart + t], rgb);
          for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<float>(rgb[ch]);
        } else {
          for (int ch = 0; ch < c; ++ch) out[ch] = static_cast<float>(first[ch * per_chart + t]);
        }
      }
    }
  }
  if (map_ == ChartMap::kPolar) {
    // North pole after the 2n x n texels, then south: the mean of the first and last rows.
    const size_t columns = 2 * static_cast<size_t>(n), rows = static_cast<size_t>(n);
    for (int ch = 0; ch < c; ++ch) {
      double north = 0, south = 0;
      for (size_t x = 0; x < columns; ++x) {
        north += texels[x * c + ch];
        south += texels[((rows - 1) * columns + x) * c + ch];
      }
      texels[(rows * columns) * c + ch] = static_cast<float>(north / columns);
      texels[(rows * columns + 1) * c + ch] = static_cast<float>(south / columns);
    }
  }
}

std::vector<uint8_t> Wavelet2dModel::plane_classes() const {
  std::vector<uint8_t> classes(static_cast<size_t>(planes()), 0);
  if (opponent()) {
    for (size_t p = 0; p < classes.size(); ++p) classes[p] = p % 3 == 0 ? 0 : 1;
  }
  return classes;
}

const std::vector<double>& Wavelet2dModel::step_scales() const {
  const int n = size_;
  if (step_scales_.size() == static_cast<size_t>(n) * n) return step_scales_;
  const std::vector<double> weight = subband_energy_weights(basis_, n, levels());
  std::vector<double> scale(static_cast<size_t>(n) * n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) scale[static_cast<size_t>(j) * n + i] = 1.0 / std::sqrt(weight[subband_of(n, levels(), i, j)]);
  }
  step_scales_ = std::move(scale);
  return step_scales_;
}

void Wavelet2dModel::quantize(const std::vector<double>& planes, uint16_t code, std::vector<int32_t>& out) const {
  const double step = format::step_from_code(code);
  const std::vector<double>& scale = step_scales();
  out.resize(planes.size());
  for (size_t i = 0; i < planes.size(); ++i) out[i] = format::quantize(planes[i], step * scale[i % scale.size()]);
  // A lone +-1 (no neighbour in its subband, nor its parent, would be nonzero) costs its whole
  // quadtree path, so it must be worth more than the dead zone's threshold: it is kept only
  // from |x| / step >= 1 - kIsolatedRounding. Measured on the LDR cube maps at 256 B - 4 KB:
  // 0.2 lowers RMSE by 0-1.3 % at equal bytes (0.3: less, 0: worse at 256 B).
  constexpr double kIsolatedRounding = 0.2;
  const int n = size_, levels = this->levels();
  const size_t per_chart = static_cast<size_t>(n) * n;
  const double zero = 1 - format::kDeadZoneRounding;  // below this, a value quantizes to 0
  for (size_t p = 0; p < planes.size() / per_chart; ++p) {
    const double* x = planes.data() + p * per_chart;
    auto scaled = [&](int i, int j) {
      const size_t t = static_cast<size_t>(j) * n + i;
      return std::fabs(x[t]) / (step * scale[t]);
    };
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        int32_t& q = out[p * per_chart + static_cast<size_t>(j) * n + i];
        if (std::abs(q) != 1 || scaled(i, j) >= 1 - kIsolatedRounding) continue;
        const int band = subband_of(n, levels, i, j);
        if (band == 0) continue;
        auto neighbour_nonzero = [&](int a, int b) {
          return a >= 0 && b >= 0 && a < n && b < n && subband_of(n, levels, a, b) == band && scaled(a, b) >= zero;
        };
        if (neighbour_nonzero(i - 1, j) || neighbour_nonzero(i + 1, j) || neighbour_nonzero(i, j - 1) ||
            neighbour_nonzero(i, j + 1)) {
          continue;
        }
        // Parent: one octave coarser, same orientation, half the coordinates within the band.
        const int octave = (band - 1) / 3, orientation = (band - 1) % 3;
        if (octave + 1 < levels) {
          const int h = n >> (octave + 1), x0 = orientation != 1 ? h : 0, y0 = orientation != 0 ? h : 0;
          const int px = (orientation != 1 ? h / 2 : 0) + (i - x0) / 2, py = (orientation != 0 ? h / 2 : 0) + (j - y0) / 2;
          if (scaled(px, py) >= zero) continue;
        }
        q = 0;
      }
    }
  }
}

std::vector<double> Wavelet2dModel::dequantize() const {
  const double step = format::step_from_code(step_code_);
  const std::vector<double>& scale = step_scales();
  std::vector<double> planes(quantized_.size());
  for (size_t i = 0; i < planes.size(); ++i) planes[i] = quantized_[i] * (step * scale[i % scale.size()]);
  return planes;
}

Status Wavelet2dModel::fit_quantized(const std::vector<double>& coefficients, FitSummary* summary) {
  const int c = channels();
  const size_t per_chart = static_cast<size_t>(size_) * size_;
  // Coefficient-major interleaved channels -> planes (chart, channel), opponent colours.
  std::vector<double> dense(coefficient_count() * c);
  const std::vector<double>& scale = step_scales();
  double largest = 0;  // of |coefficient| / step scale: what the base step is compared with
  for (size_t i = 0; i < coefficient_count(); ++i) {
    const size_t chart = i / per_chart, t = i % per_chart;
    double v[4];
    if (opponent()) rgb_to_opponent(coefficients[i * 3], coefficients[i * 3 + 1], coefficients[i * 3 + 2], v);
    else for (int ch = 0; ch < c; ++ch) v[ch] = coefficients[i * c + ch];
    for (int ch = 0; ch < c; ++ch) {
      dense[(chart * c + ch) * per_chart + t] = v[ch];
      largest = std::max(largest, std::fabs(v[ch]) / scale[t]);
    }
  }
  const SubbandLayout layout = subband_layout();
  const std::vector<uint8_t> classes = plane_classes();
  format::ByteWriter config;
  write_config(config);
  std::vector<int32_t> q;
  auto coded_at = [&](uint16_t code) {
    quantize(dense, code, q);
    return encode_subbands(layout, q, classes);
  };
  int probes = 0;
  auto size_at = [&](uint16_t code) {
    ++probes;
    return format::blob_size(config.size(), 2 + coded_at(code).size());
  };
  // Codes between the finest step that quantizes without clamping (|q| < 2^23) and the
  // coarsest that keeps the largest coefficient.
  largest = std::max(largest, 1e-30);
  const uint16_t finest = static_cast<uint16_t>(std::min(65535, format::code_at_most(largest / (1 << 23)) + 1));
  const uint16_t coarsest = std::max(finest, format::code_at_most(largest / (1 - format::kDeadZoneRounding)));
  // No budget: about 12 bits below the largest coefficient, close to the float fit.
  uint16_t code = static_cast<uint16_t>(std::max(static_cast<int>(finest), static_cast<int>(coarsest) - 12 * 256));
  if (context().budget != 0) {
    const auto fitting = format::finest_code_within(finest, coarsest, context().budget, size_at);
    if (!fitting) {
      return Status::Invalid(spec() + ": the budget of " + std::to_string(context().budget) +
                             " bytes does not hold even an empty quantized payload");
    }
    code = *fitting;
  }
  coded_ = coded_at(code);
  step_code_ = code;
  quantize(dense, code, quantized_);
  synthesize(dequantize(), opponent());
  if (summary) {
    summary->method = "grid area fit + " + std::string(to_string(basis_)) + " transform + quantization (range coded)";
    summary->termination = "converged";
    summary->iterations = probes;
    const auto nonzero = std::count_if(quantized_.begin(), quantized_.end(), [](int32_t v) { return v != 0; });
    summary->notes.push_back("step " + std::to_string(format::step_from_code(code)) + ", " + std::to_string(nonzero) +
                             " of " + std::to_string(quantized_.size()) + " coefficients nonzero");
  }
  return Status::Ok();
}

Status Wavelet2dModel::fit(const Target& target, const FitOptions& options, FitSummary* summary) {
  if (target.channels() != channels()) return Status::Invalid("target has a different channel count than the model");
  if (size_ != 0) {
    // The payload is at most the budget: refuse before fitting what it cannot pay for.
    if (quantized() && context().budget != 0 && coefficient_count() > quantized_texel_limit(context().budget)) {
      return Status::Invalid(spec() + ": " + std::to_string(coefficient_count()) + " texels need a payload of at least " +
                             std::to_string((coefficient_count() - kMaxTexels + kTexelsPerPayloadByte - 1) / kTexelsPerPayloadByte) +
                             " bytes (" + std::to_string(kTexelsPerPayloadByte) + " texels per byte beyond 2^20); the budget is " +
                             std::to_string(context().budget));
    }
    SPHC_RETURN_IF_ERROR(fit_charts(target, options, summary));
    if (quantized() && coefficient_count() > quantized_texel_limit(2 + coded_.size())) {
      return Status::Invalid(spec() + ": " + std::to_string(coefficient_count()) + " texels need a payload of at least " +
                             std::to_string((coefficient_count() - kMaxTexels + kTexelsPerPayloadByte - 1) / kTexelsPerPayloadByte) +
                             " bytes (" + std::to_string(kTexelsPerPayloadByte) + " texels per byte beyond 2^20); this one has " +
                             std::to_string(2 + coded_.size()));
    }
    return Status::Ok();
  }
  // The finest chart grid with no more texels than samples (the input's resolution), within
  // the texels the budget can pay for (quantized: the payload is at most the budget).
  const size_t limit = std::min(target.size(), quantized() ? quantized_texel_limit(context().budget == 0 ? kMaxQuantizedTexels
                                                                                                          : context().budget)
                                                           : kMaxTexels);
  size_ = 1;
  while (size_ < 1024 && static_cast<size_t>(chart_count(map_)) * (2 * size_) * (2 * size_) <= limit) size_ *= 2;
  for (;;) {
    SPHC_RETURN_IF_ERROR(fit_charts(target, options, summary));
    // The finest step that fits may leave the payload well below the budget: then the next
    // smaller chart, as a decoder would refuse this one.
    if (!quantized() || size_ == 1 || coefficient_count() <= quantized_texel_limit(2 + coded_.size())) return Status::Ok();
    size_ /= 2;
    if (summary) *summary = FitSummary{};
  }
}

Status Wavelet2dModel::fit_charts(const Target& target, const FitOptions& options, FitSummary* summary) {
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
  if (quantized()) return fit_quantized(coefficients, summary);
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
  if (quantized()) {
    // Before anything is allocated: does the payload pay for the chart (kTexelsPerPayloadByte)?
    const size_t payload_bytes = r.remaining();
    if (coefficient_count() > quantized_texel_limit(payload_bytes)) {
      return Status::Corrupt("wavelet2d: " + std::to_string(coefficient_count()) + " texels in a quantized payload of " +
                             std::to_string(payload_bytes) + " bytes (at most 2^20 + " +
                             std::to_string(kTexelsPerPayloadByte) + " per payload byte: " +
                             std::to_string(quantized_texel_limit(payload_bytes)) + ")");
    }
    step_code_ = r.u16();
    if (!r.ok()) return r.status();
    const auto bytes = r.take(r.remaining());
    coded_.assign(bytes.begin(), bytes.end());
    quantized_ = decode_subbands(subband_layout(), coded_, plane_classes(), format::kMaxQuantized);
    auto grid = make_grid();
    if (!grid.ok()) return Status::Corrupt("wavelet2d: " + grid.status().message());
    grid_ = std::move(grid.value());
    synthesize(dequantize(), opponent());
    const auto& texels = dynamic_cast<GridModel&>(*grid_).values();
    if (!std::all_of(texels.begin(), texels.end(), [](float v) { return std::isfinite(v); })) {
      return Status::Corrupt("wavelet2d: the quantized coefficients reconstruct to values beyond float range");
    }
    return Status::Ok();
  }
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
  f.quantized = true;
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
      if (static_cast<size_t>(chart_count(m)) * (*size) * (*size) > texel_limit(context.precision)) {
        return Status::Invalid("wavelet2d: size " + std::to_string(*size) + " gives more than " +
                               std::to_string(texel_limit(context.precision)) + " texels" +
                               (context.precision == Precision::kQuantized ? "" : " (quantized storage allows more)"));
      }
    }
    return std::unique_ptr<Model>(std::make_unique<Wavelet2dModel>(context, m, b, size ? static_cast<int>(*size) : 0));
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const uint8_t map = config.u8(), basis = config.u8();
    const uint64_t size = config.varint();
    if (!config.ok()) return config.status();
    if (map > 3) {
      return Status::Corrupt("wavelet2d: map " + std::to_string(map) + " is not 0 (octa), 1 (cube), 2 (healpix) or 3 (polar)");
    }
    if (basis > 2) return Status::Corrupt("wavelet2d: basis " + std::to_string(basis) + " is not 0, 1 or 2");
    if (size < 1 || size > 1024 || !std::has_single_bit(size) ||
        static_cast<size_t>(chart_count(static_cast<ChartMap>(map))) * size * size > texel_limit(context.precision)) {
      return Status::Corrupt("wavelet2d: chart size " + std::to_string(size) + " is not a power of two with at most " +
                             std::string(context.precision == Precision::kQuantized ? "6 * 2^20" : "2^20") +
                             " texels in all charts");
    }
    return std::unique_ptr<Model>(std::make_unique<Wavelet2dModel>(context, static_cast<ChartMap>(map),
                                                                   static_cast<WaveletBasis>(basis), static_cast<int>(size)));
  };
  return f;
}

}  // namespace sphc
