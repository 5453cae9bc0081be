// Auto-selection for `sphc encode --max-rmse X | --min-ssim Y | --max-bytes B | -m auto`: the
// smallest blob over candidate model specs and their sizes that meets an error target on one
// input, or, with a byte ceiling and no target, the blob of lowest RMSE within the ceiling.
//
// The search (per candidate, smallest blob first):
//   1. The candidate's smallest blob is found by bisection on the budget with model
//      construction only (no fit). A candidate whose smallest blob exceeds the ceiling, or the
//      size of the best blob found so far, cannot win and is skipped without a fit.
//   2. Galloping: fits at the smallest size, then at doubling budgets up to the upper bound
//      (the ceiling, or the best blob so far), until one meets the target. The largest fit is
//      thus at most twice the size the candidate needs.
//   3. Bisection between the last budget that missed and the first that met, on the sizes the
//      candidate can actually produce (model construction tells a budget's blob size before
//      any fit), until the bracket is within size_tolerance.
// Error is assumed to fall with size; where a fitter breaks that (random initializations) the
// result is still a blob that meets the target, though perhaps not the smallest.
// Without --max-bytes the ceiling is the input's raw float size (no point compressing beyond).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "codec/encode.h"
#include "core/status.h"
#include "image/spherical_image.h"
#include "model/model.h"

namespace sphc::eval {

struct SelectionTarget {
  std::optional<double> max_rmse;  // rmse of the decoded blob <= this
  std::optional<double> min_ssim;  // ssim of the decoded blob >= this
  size_t max_bytes = 0;            // ceiling on the blob size; 0: the input's raw size
  bool has_error_target() const { return max_rmse.has_value() || min_ssim.has_value(); }
};

// The default target of `-m auto` without any target: RMSE at most this fraction of the
// input's RMS value (over the domain's pixel centres and channels).
inline constexpr double kDefaultRelativeRmse = 0.05;
double input_rms(const SphericalImage& image, Domain domain);

struct SelectionOptions {
  SelectionTarget target;
  std::vector<std::string> candidates;  // empty: default_candidates(context.domain)
  ModelContext context;                 // domain and precision; budget and channels are set per probe
  FitOptions fit;
  double size_tolerance = 0.03;  // bisection stops when the bracket is within 3 % (or 1 byte)
  // Decisions (skips, probes, brackets) in plain words, for `-v`.
  std::function<void(const std::string&)> explain;
};

// One spec per registered family that supports the domain, with default parameters; grid
// families with a fit=lsq choice also as NAME:fit=lsq (least squares often wins at equal size);
// families with a quantized form also as NAME@q (per map where they have a map choice).
// A candidate "SPEC@P" (P = f32, f16 or q) is encoded with storage precision P instead of the
// options' precision.
std::vector<std::string> default_candidates(Domain domain);

enum class CandidateOutcome {
  kMeets,         // met the target (bytes: its smallest meeting blob)
  kMisses,        // missed the target up to its upper bound (bytes: its largest probe)
  kCannotWin,     // skipped: its smallest blob is larger than the ceiling or the best so far
  kFailed,        // could not be built or fitted (reason)
  kWithinCeiling  // lowest-error mode: its blob at the ceiling (bytes, metrics)
};
const char* to_string(CandidateOutcome outcome);

struct CandidateReport {
  std::string candidate;  // spec as listed
  CandidateOutcome outcome = CandidateOutcome::kFailed;
  std::string model;      // resolved spec of the reported blob
  size_t bytes = 0;
  Metrics metrics;
  int fits = 0;           // encodes spent on it
  std::string reason;
};

struct Selection {
  std::string mode;  // "smallest meeting target" | "lowest rmse within max bytes"
  SelectionTarget target;  // with max_bytes resolved
  EncodeResult chosen;     // the winning encode; metrics measured on its decoded blob
  std::string chosen_candidate;
  std::vector<CandidateReport> ranking;  // winner first, then runners-up, then the rest
  int fits = 0;
};

// Fails with kInvalidArgument when no candidate meets the target within the ceiling (the message
// lists each candidate's best), or when there is no candidate.
Result<Selection> select_model(const SphericalImage& image, const SelectionOptions& options);

}  // namespace sphc::eval
