// Quantized fits of srbf and mix (precision q; the payload is quantized_payload.h's).
//
// The search is cheap because the error of any amplitude set for one geometry needs no pass
// over the samples: with the normal equations (gram, rhs) of that geometry it is the
// quadratic form of lsq.h's AmplitudeSystem. So per geometry the samples are read once, and
// then every subset of its lobes and every step is measured exactly:
//   - mix: for each fitted geometry (when the budget chose the lobe count: a fit of that count
//     and one of half of it) and each geometry precision (direction bits, sharpness step, frame angle bits) the
//     lobes are quantized and the amplitudes refitted by least squares for the quantized
//     geometry (the refit compensates most of the geometry's error); when the lobe count came
//     from the budget, the least important lobes (contribution energy G_ii |a_i|^2) are also
//     dropped in steps, since a lobe costs its geometry even when its amplitudes are zero.
//   - srbf: the centres and width follow the lobe count, so each count tried has its own
//     geometry; the dead zone then zeroes what the budget cannot pay for.
// For each candidate the rate control (format::finest_code_within) finds the finest amplitude
// step whose blob fits; the candidate of lowest error on the fine samples wins.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/colour.h"
#include "format/blob.h"
#include "format/quantizer.h"
#include "mixture/lsq.h"
#include "mixture/mixture_model.h"

namespace sphc::mixture {
namespace {

struct GeometryPrecision {
  uint8_t direction_bits, sharpness_shift, angle_bits;
};
// From coarse to fine; about one more bit per axis and a finer sharpness step each.
constexpr GeometryPrecision kPrecisions[] = {{9, 2, 5}, {10, 3, 6}, {11, 3, 6}, {12, 4, 7}, {13, 5, 8}, {14, 5, 9}};
constexpr GeometryPrecision kDefaultPrecision = {12, 4, 7};  // no budget
// Fractions of the fitted lobes kept (mix, lobes from the budget), and lobe counts relative to
// the budget's (srbf).
constexpr double kKeptFractions[] = {1.0, 0.8, 0.64, 0.5};
constexpr double kSrbfFractions[] = {1.0, 0.75, 0.56, 0.42};

// Kernel, lobe count (varint), centres or fitter, nonneg (SPEC.md).
size_t config_size(int lobes) { return 3 + format::varint_size(static_cast<uint64_t>(lobes)); }

// Quantized geometry of the lobes at one precision, sorted by centre code.
QuantizedMixture quantize_geometry(const std::vector<Lobe>& lobes, KernelType kernel, Domain domain, GeometryPrecision p) {
  QuantizedMixture q;
  q.direction_bits = p.direction_bits;
  q.sharpness_shift = p.sharpness_shift;
  q.angle_bits = is_anisotropic(kernel) ? p.angle_bits : 0;
  const double scale = std::ldexp(1.0, p.sharpness_shift);
  auto sharpness = [&](double u, double lo, double hi) {
    const int32_t q_lo = static_cast<int32_t>(std::ceil(lo * scale)), q_hi = static_cast<int32_t>(std::floor(hi * scale));
    return std::clamp(static_cast<int32_t>(std::lround(u * scale)), q_lo, q_hi);
  };
  struct Entry {
    uint32_t code;
    size_t index;
  };
  std::vector<Entry> order;
  for (size_t i = 0; i < lobes.size(); ++i) order.push_back({encode_direction(lobe_centre(lobes[i]), p.direction_bits, domain), i});
  std::stable_sort(order.begin(), order.end(), [](const Entry& a, const Entry& b) { return a.code < b.code; });
  QuantizedLayout layout;
  layout.kernel = kernel;
  layout.domain = domain;
  for (const Entry& e : order) {
    const Lobe& l = lobes[e.index];
    q.directions.push_back(e.code);
    q.u1.push_back(sharpness(l.u1, min_u(kernel), kMaxU));
    if (is_anisotropic(kernel)) {
      q.u2.push_back(sharpness(l.u2, -kMaxU, kMaxU));
      // The frame angle of the fitted tangent about the quantized centre.
      q.psi.push_back(0);
      const Lobe centre = decode_lobe(q, q.directions.size() - 1, layout);
      const auto fitted = lobe_frame(l.theta, l.phi, l.psi);
      const Lobe turned = lobe_from_axes(lobe_centre(centre), Vec3(fitted.t[0], fitted.t[1], fitted.t[2]), 0, 0);
      const double turns = std::ldexp(1.0, q.angle_bits);
      const int64_t a = std::llround(turned.psi / kPi * turns);
      q.psi.back() = static_cast<uint32_t>(((a % static_cast<int64_t>(turns)) + static_cast<int64_t>(turns)) %
                                           static_cast<int64_t>(turns));
    }
  }
  return q;
}

QuantizedMixture subset_geometry(const QuantizedMixture& all, const std::vector<int>& keep) {
  QuantizedMixture q;
  q.direction_bits = all.direction_bits;
  q.sharpness_shift = all.sharpness_shift;
  q.angle_bits = all.angle_bits;
  for (int i : keep) {
    q.directions.push_back(all.directions[i]);
    q.u1.push_back(all.u1[i]);
    if (!all.u2.empty()) q.u2.push_back(all.u2[i]);
    if (!all.psi.empty()) q.psi.push_back(all.psi[i]);
  }
  return q;
}

// One candidate: a geometry (quantized or fixed), its system, and the quantized amplitudes.
struct Candidate {
  QuantizedMixture q;
  std::vector<uint8_t> bytes;
  int lobes = 0;
  double error = INFINITY;  // pixel-weighted squared error on the fine samples
  double weight = 1;        // its normalization: error / weight is the mean squared error
};

// Quantizes the least-squares amplitudes of `system` (RGB, lobe rows then the offset row)
// with the finest step whose blob fits the budget; fills c->q's amplitudes and step, c->bytes
// and c->error. False when even the coarsest step does not fit.
bool quantize_amplitudes(const AmplitudeSystem& system, const Eigen::MatrixXd& x, const QuantizedLayout& layout,
                         size_t config_bytes, size_t budget, Candidate* c) {
  const int ch = layout.channels;
  const int n = layout.lobes;
  Eigen::MatrixXd opponent = x;  // (n + 1) x ch
  double largest = 1e-30;
  for (int i = 0; i <= n; ++i) {
    if (ch == 3) {
      double v[3];
      rgb_to_opponent(x(i, 0), x(i, 1), x(i, 2), v);
      for (int k = 0; k < 3; ++k) opponent(i, k) = v[k];
    }
    for (int k = 0; k < ch; ++k) largest = std::max(largest, std::fabs(opponent(i, k)));
  }
  QuantizedMixture& q = c->q;
  auto fill = [&](uint16_t code) {
    const double step = format::step_from_code(code);
    q.step_code = code;
    q.amplitudes.resize(static_cast<size_t>(n) * ch);
    q.offset.resize(ch);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < ch; ++k) q.amplitudes[i * ch + k] = format::quantize(opponent(i, k), step);
    }
    for (int k = 0; k < ch; ++k) q.offset[k] = format::quantize(opponent(n, k), step);
    c->bytes = encode_quantized(q, layout);
    return format::blob_size(config_bytes, c->bytes.size());
  };
  const uint16_t finest = static_cast<uint16_t>(std::min(65535, format::code_at_most(largest / (1 << 23)) + 1));
  const uint16_t coarsest = std::max(finest, format::code_at_most(largest / (1 - format::kDeadZoneRounding)));
  uint16_t code = static_cast<uint16_t>(std::max(static_cast<int>(finest), static_cast<int>(coarsest) - 12 * 256));
  if (budget != 0) {
    const auto fitting = format::finest_code_within(finest, coarsest, budget, fill);
    if (!fitting) return false;
    code = *fitting;
  }
  fill(code);
  Mixture decoded(layout.kernel, ch);
  if (!dequantize(q, layout, std::vector<Lobe>(static_cast<size_t>(n)), &decoded).ok()) return false;
  Eigen::MatrixXd xq(n + 1, ch);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < ch; ++k) xq(i, k) = decoded.amplitude(i, k);
  }
  for (int k = 0; k < ch; ++k) xq(n, k) = decoded.offset()[k];
  c->lobes = n;
  c->error = system.squared_error(xq);
  c->weight = std::max(system.weight, 1e-300);
  return true;
}

}  // namespace

QuantizedLayout MixtureModel::quantized_layout() const {
  QuantizedLayout layout;
  layout.fixed_centers = config_.fixed_centers;
  layout.kernel = config_.kernel;
  layout.lobes = config_.lobes;
  layout.channels = channels();
  layout.domain = context().domain;
  layout.centers = config_.centers;
  return layout;
}

Status MixtureModel::fit_quantized(const FitSamples& fine, const std::vector<std::vector<Lobe>>& geometries,
                                   const FitOptions& options, FitSummary& summary) {
  const size_t budget = context().budget;
  const bool search = budget != 0;
  const bool fewer = search && config_.lobes_from_budget;
  Candidate best;
  int tried = 0;
  auto consider = [&](Candidate& c) {
    ++tried;
    if (c.error < best.error) best = std::move(c);
  };
  auto amplitudes_for = [&](const AmplitudeSystem& system) { return solve_amplitudes(system, config_.nonneg); };
  if (config_.fixed_centers) {
    std::vector<int> counts;
    for (double f : kSrbfFractions) {
      const int n = std::max(1, static_cast<int>(std::lround(f * config_.lobes)));
      if (std::find(counts.begin(), counts.end(), n) == counts.end()) counts.push_back(n);
      if (!fewer) break;
    }
    for (int n : counts) {
      Mixture m(config_.kernel, channels());
      m.set_lobes(fixed_center_lobes(config_.kernel, n, config_.centers, context().domain));
      const AmplitudeSystem system = amplitude_system(m, fine, true, options.threads);
      auto x = amplitudes_for(system);
      if (!x.ok()) return x.status();
      QuantizedLayout layout = quantized_layout();
      layout.lobes = n;
      Candidate c;
      if (quantize_amplitudes(system, x.value(), layout, config_size(n), budget, &c)) consider(c);
    }
  } else {
    std::vector<GeometryPrecision> precisions;
    if (search) precisions.assign(std::begin(kPrecisions), std::end(kPrecisions));
    else precisions.push_back(kDefaultPrecision);
    for (size_t g = 0; g < geometries.size(); ++g) {
      for (const GeometryPrecision& p : precisions) {
        const QuantizedMixture all = quantize_geometry(geometries[g], config_.kernel, context().domain, p);
        QuantizedLayout layout = quantized_layout();
        layout.lobes = static_cast<int>(all.directions.size());
        Mixture m(config_.kernel, channels());
        std::vector<Lobe> lobes;
        for (size_t i = 0; i < all.directions.size(); ++i) lobes.push_back(decode_lobe(all, i, layout));
        m.set_lobes(std::move(lobes));
        const AmplitudeSystem system = amplitude_system(m, fine, true, options.threads);
        auto x = amplitudes_for(system);
        if (!x.ok()) return x.status();
        // Lobes by the energy of their contribution, most important first (ties by index).
        const int n = layout.lobes;
        std::vector<double> importance(n);
        for (int i = 0; i < n; ++i) importance[i] = system.gram(i, i) * x.value().row(i).squaredNorm();
        std::vector<int> ranked(n);
        std::iota(ranked.begin(), ranked.end(), 0);
        std::stable_sort(ranked.begin(), ranked.end(), [&](int a, int b) { return importance[a] > importance[b]; });
        std::vector<int> counts;
        for (double f : kKeptFractions) {
          const int k = std::max(1, static_cast<int>(std::lround(f * n)));
          if (std::find(counts.begin(), counts.end(), k) == counts.end()) counts.push_back(k);
          if (!fewer) break;
        }
        for (int k : counts) {
          Candidate c;
          if (k == n) {
            c.q = all;
            layout.lobes = n;
            if (quantize_amplitudes(system, x.value(), layout, config_size(n), budget, &c)) consider(c);
            continue;
          }
          std::vector<int> keep(ranked.begin(), ranked.begin() + k);
          std::sort(keep.begin(), keep.end());  // storage order: by centre code
          const AmplitudeSystem sub = system.subset(keep);
          auto xs = amplitudes_for(sub);
          if (!xs.ok()) return xs.status();
          c.q = subset_geometry(all, keep);
          layout.lobes = k;
          if (quantize_amplitudes(sub, xs.value(), layout, config_size(k), budget, &c)) consider(c);
        }
      }
    }
  }
  if (!std::isfinite(best.error)) {
    return Status::Invalid(spec() + ": the budget of " + std::to_string(budget) +
                           " bytes does not hold even the coarsest quantized payload");
  }
  config_.lobes = best.lobes;
  const QuantizedLayout layout = quantized_layout();
  std::vector<Lobe> fixed;
  if (config_.fixed_centers) fixed = fixed_center_lobes(config_.kernel, config_.lobes, config_.centers, context().domain);
  mixture_ = Mixture(config_.kernel, channels());
  SPHC_RETURN_IF_ERROR(dequantize(best.q, layout, fixed, &mixture_));
  coded_ = std::move(best.bytes);
  std::string note = "quantized: " + std::to_string(config_.lobes) + " lobes, amplitude step " +
                     std::to_string(format::step_from_code(best.q.step_code));
  if (!config_.fixed_centers) {
    note += ", direction bits " + std::to_string(best.q.direction_bits) + ", sharpness step 2^-" +
            std::to_string(best.q.sharpness_shift);
    if (is_anisotropic(config_.kernel)) note += ", angle bits " + std::to_string(best.q.angle_bits);
  }
  note += " (best of " + std::to_string(tried) + " configurations, rmse on the fit samples " +
          std::to_string(std::sqrt(best.error / best.weight)) + ")";
  summary.notes.push_back(note);
  return Status::Ok();
}

Status MixtureModel::read_quantized(format::ByteReader& r) {
  const auto bytes = r.take(r.remaining());
  if (!r.ok()) return r.status();
  const QuantizedLayout layout = quantized_layout();
  auto q = decode_quantized(bytes, layout);
  if (!q.ok()) return q.status();
  std::vector<Lobe> fixed;
  if (config_.fixed_centers) fixed = fixed_center_lobes(config_.kernel, config_.lobes, config_.centers, context().domain);
  SPHC_RETURN_IF_ERROR(dequantize(q.value(), layout, fixed, &mixture_));
  coded_.assign(bytes.begin(), bytes.end());
  return Status::Ok();
}

}  // namespace sphc::mixture
