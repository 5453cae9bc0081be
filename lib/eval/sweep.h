// The sweep engine of `sphc eval`: every input x model spec x byte budget is encoded with the
// library's pipeline (codec/encode.h), decoded from its blob and measured (metrics/metrics.h).
//
// Row contract (units):
//   bytes, payload_bytes   blob size with header and checksum / the model payload alone, bytes
//   rmse, rmse_sa, ssim    survey Sec. 2.2, decoded blob against the input at its pixel centres
//   encode_s               model construction, fit and serialization (encode_image), seconds
//   decode_s               blob parsing plus evaluation at every pixel centre of the input
//                          (decode_blob + render_like), seconds
//   lookup_ns              mean wall time of one Model::eval on one thread over a fixed set of
//                          pseudo-random directions in the domain (seeded, the same for every
//                          row), the fastest of 5 trials, nanoseconds
// Timings are wall-clock and depend on the machine and on what runs beside the sweep (--jobs);
// everything else is deterministic: the same inputs and options give the same rows in the same
// order (input-major, then spec, then budget) for any number of jobs.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/sphere.h"
#include "core/status.h"
#include "eval/statistics.h"
#include "format/model_kind.h"
#include "image/spherical_image.h"

namespace sphc::eval {

struct SweepInput {
  std::string name;     // the path as given
  std::string dataset;  // the data set it belongs to: its parent folder's name (see dataset_of)
  std::shared_ptr<const SphericalImage> image;  // read once, shared by all rows
  std::string read_error;  // when the input could not be read (image null): its rows fail with it
};

// "../data/hdr/sky.exr" -> "hdr", "../data/ndf/bunny/" -> "ndf", "sky.exr" -> "." .
std::string dataset_of(const std::string& path);

struct SweepOptions {
  std::vector<std::string> specs;  // as given, e.g. "mix:kernel=vmf"
  std::vector<size_t> budgets;     // bytes, each > 0
  Domain domain = Domain::kSphere;
  format::Precision precision = format::Precision::kF32;
  int restarts = 1;                // encodes per row with seeds 0..restarts-1
  int jobs = 1;                    // rows evaluated at once
  int threads = 0;                 // threads of each row's fit and rendering; 0: cores / jobs
  int lookup_directions = 4096;
  double lookup_min_seconds = 0.002;  // each trial repeats the set until this much time
  // > 0: each row runs in a child process that is stopped after this many seconds of wall time;
  // the row is then reported as timed out and the sweep goes on (a fitting thread cannot be
  // stopped from outside, a process can). 0: rows run in this process, without a cap.
  double row_timeout_s = 0;
  // > 0: the whole sweep's wall-time budget from the start of run_sweep. Rows not started by
  // then are reported as timed out ("not started"); rows running then are capped at it (which
  // runs them in child processes, as row_timeout_s does). 0: no budget.
  double time_budget_s = 0;
};

// Checks the options and that every spec builds for the domain at the largest budget; the
// message names the violated constraint.
Status validate(const SweepOptions& options);

enum class RowStatus {
  kOk,
  kSkipped,  // the spec has no configuration within this budget (an expected gap of a sweep)
  kFailed,   // anything else: the fit, the blob or the measurement failed
  kTimedOut, // stopped at SweepOptions::row_timeout_s (counted with the failed rows in summaries)
};
const char* to_string(RowStatus status);  // "ok", "skipped", "failed", "timeout"

struct RestartStats {
  int count = 0;
  FiveNumbers rmse;  // over the seeds 0..count-1
};

struct SweepRow {
  std::string input, dataset;
  std::string spec;   // as requested
  std::string model;  // resolved by the model, e.g. "cube:size=9,fit=area"
  size_t budget = 0;
  RowStatus status = RowStatus::kFailed;
  std::string error;  // why, when not ok
  size_t bytes = 0, payload_bytes = 0;
  double rmse = 0, rmse_sa = 0, ssim = 0;
  double encode_s = 0, decode_s = 0, lookup_ns = 0;
  std::string fit_method, fit_termination;
  std::optional<RestartStats> restarts;  // when options.restarts > 1 (values above: seed 0)
};

// Evaluates one row with `threads` threads (in this process; run_sweep applies row_timeout_s).
SweepRow evaluate_row(const SweepInput& input, const std::string& spec, size_t budget, const SweepOptions& options,
                      int threads);

// Called once per finished row, in completion order, never concurrently.
using RowCallback = std::function<void(size_t index, const SweepRow& row)>;

// All rows, in the deterministic order input x spec x budget. Never fails as a whole: a row
// that fails carries its error.
std::vector<SweepRow> run_sweep(const std::vector<SweepInput>& inputs, const SweepOptions& options,
                                const RowCallback& on_row = {});

// The fixed direction set of lookup_ns: `n` uniform pseudo-random directions (a fixed seed),
// mirrored into z >= 0 for the hemisphere.
std::vector<Vec3> lookup_directions(int n, Domain domain);

}  // namespace sphc::eval
