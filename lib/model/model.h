// The one interface every spherical function representation implements.
//
// Life of a model: a ModelFamily (registry.h) builds it from a spec string and a ModelContext,
// choosing the largest configuration whose blob fits the byte budget; fit() adapts its
// parameters to a Target; eval() reconstructs it at any direction; write_config() and
// write_payload() serialize it, and the family's decode() reads it back from a blob.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/sphere.h"
#include "core/status.h"
#include "format/bytes.h"
#include "format/model_kind.h"
#include "target/target.h"

namespace sphc {

using format::ModelKind;
using format::Precision;

// What a model is built for. budget == 0 means no byte budget (sizes come from the spec).
struct ModelContext {
  Domain domain = Domain::kSphere;
  int channels = 3;
  Precision precision = Precision::kF32;
  size_t budget = 0;
  // Decoding: the blob's Model_Version, for payload encodings that changed between versions;
  // 0 when encoding (the newest).
  uint8_t blob_model_version = 0;
};

// Progress callback: fraction in [0, 1]. Called from the fitting thread.
using ProgressFn = std::function<void(double fraction)>;

struct FitOptions {
  int threads = 1;
  uint64_t seed = 0;  // for fitters with random initialization; fixed seed, fixed result
  ProgressFn progress;
};

// What a fit did, for `-v` and for the JSON reports.
struct FitSummary {
  std::string method;       // e.g. "area average", "least squares (CG)", "reduce-em"
  std::string termination;  // e.g. "converged", "max iterations"
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  std::vector<std::string> notes;
};

class Model {
 public:
  explicit Model(ModelContext context) : context_(context) {}
  virtual ~Model() = default;
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  virtual ModelKind kind() const = 0;
  // Bumped when the model's config or payload encoding changes; stored in the blob.
  virtual uint8_t model_version() const { return 1; }
  // The resolved spec: every parameter explicit, e.g. "cube:size=16,fit=area".
  virtual std::string spec() const = 0;
  const ModelContext& context() const { return context_; }
  int channels() const { return context_.channels; }

  virtual Status fit(const Target& target, const FitOptions& options, FitSummary* summary) = 0;

  // Writes channels() values for direction d (unit length).
  virtual void eval(const Vec3& d, float* out) const = 0;
  // Batched evaluation; out holds dirs.size() * channels() values. Override where batching pays.
  virtual void eval_batch(std::span<const Vec3> dirs, float* out) const;

  virtual void write_config(format::ByteWriter& w) const = 0;
  virtual void write_payload(format::ByteWriter& w) const = 0;
  // Reads the payload written by write_payload for this configuration. Must check every count
  // against r.remaining_at_least() before allocating; the caller checks for trailing bytes.
  virtual Status read_payload(format::ByteReader& r) = 0;

  // Scalars the payload stores (e.g. supports x channels). Quantized blobs (Precision::
  // kQuantized) know their size only after the fit, so budget sizing takes the configuration
  // whose f16 payload would need kQuantizedHeadroom times the budget; 0: not sized that way.
  virtual size_t stored_value_count() const { return 0; }

  // Model parameters for `sphc info` (resolution, band count, lobes, area deviation, ...).
  virtual nlohmann::json describe() const { return nlohmann::json::object(); }

 private:
  ModelContext context_;
};

// How much larger than the budget a quantized configuration's f16 payload may be: the
// quantizer's dead zone and entropy coder bring it back under the budget.
inline constexpr double kQuantizedHeadroom = 2.5;

// Blob size of the model as configured (header, config, payload, checksum).
size_t model_blob_size(const Model& model);
size_t model_payload_size(const Model& model);

}  // namespace sphc
