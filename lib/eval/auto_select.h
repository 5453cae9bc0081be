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
//
// Screening (skipped with `exhaustive`): a fit on a coarse copy of the input (2x2 box averages,
// image/downsample.h, halved while the copy keeps kScreenTexelsPerByte texels per budget byte,
// so the model stays coarser than the copy's pixels) costs a fraction of a full fit, and its
// RMSE against the copy is about a lower bound of the full fit's RMSE: the copy's pixels are
// the orthogonal projection of the input's, so the full error is the copy-level error of the
// model's block means plus the within-block variance, and the copy's fit is at least as good
// at the copy level as the full fit's block means (for a fitter near its optimum). The bound
// used is (1 - kScreenMargin) x the screened RMSE; a candidate whose configuration depends on
// the input's resolution (its resolved spec on the copy differs from its spec before the fit,
// e.g. a wavelet's default depth) is never skipped on a screen.
//   - Lowest-error mode: every candidate is screened at the ceiling, full fits go in order of
//     screened RMSE, and a candidate whose bound exceeds the best full RMSE so far cannot win.
//   - Target mode (rmse): candidates are searched in order of their screened RMSE at the
//     largest budget a copy allows (a strong one then meets the target early and caps the rest
//     at its size); the gallop runs on the copy first; budgets whose bound misses the target
//     are not fitted in full, and a candidate whose bound misses it up to the upper bound
//     cannot win. An ssim target is not bounded this way and is not screened.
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
  bool exhaustive = false;       // no screening: every candidate is fitted in full (the skips
                                 // by blob size, which are exact, still apply)
  // Decisions (skips, probes, brackets) in plain words, for `-v`.
  std::function<void(const std::string&)> explain;
};

// One spec per registered family that supports the domain, with default parameters; grid
// families with a fit=lsq choice also as NAME:fit=lsq (least squares often wins at equal size);
// families with a quantized form also as NAME@q (per map where they have a map choice).
// A candidate "SPEC@P" (P = f32, f16 or q) is encoded with storage precision P instead of the
// options' precision.
std::vector<std::string> default_candidates(Domain domain);

// A coarse copy keeps at least this many texels per byte of the budget screened.
inline constexpr size_t kScreenTexelsPerByte = 16;
// The lower bound of a full fit's RMSE is (1 - kScreenMargin) x its screened RMSE. Measured
// full/screened ratios were never below 1 (apartment sample at 1 KB: 1.03-1.31 over the 35
// bounded default candidates; docs/eval.md, "Screening"); the margin covers fitters that land
// differently on the copy (random starts, iteration limits).
inline constexpr double kScreenMargin = 0.15;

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
  int screen_fits = 0;    // encodes on coarse copies
  std::optional<double> screen_rmse;  // its screened RMSE at the last screened budget
  std::string reason;
};

struct Selection {
  std::string mode;  // "smallest meeting target" | "lowest rmse within max bytes"
  SelectionTarget target;  // with max_bytes resolved
  EncodeResult chosen;     // the winning encode; metrics measured on its decoded blob
  std::string chosen_candidate;
  std::vector<CandidateReport> ranking;  // winner first, then runners-up, then the rest
  int fits = 0;
  int screen_fits = 0;  // encodes on coarse copies (cheaper by their texel ratio)
};

// Fails with kInvalidArgument when no candidate meets the target within the ceiling (the message
// lists each candidate's best), or when there is no candidate.
Result<Selection> select_model(const SphericalImage& image, const SelectionOptions& options);

}  // namespace sphc::eval
