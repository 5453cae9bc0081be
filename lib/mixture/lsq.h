// Linear least squares for the amplitudes of a mixture with fixed geometry (survey Sec. 5.3):
//   minimize sum_s pixels_s (f_sc - offset_c - sum_i a_ic G_i(d_s))^2   per channel c,
// i.e. the per-pixel RMSE of the metrics. The normal equations (A^T W A + eps I) x = A^T W b are
// accumulated in parallel over fixed chunks (deterministic) and solved by LDL^T; eps is a
// tiny ridge (1e-10 of the mean diagonal) that only decides lobes the samples cannot tell
// apart (the survey's regularized variant with a negligible epsilon).
// nonneg: amplitudes constrained to >= 0 (the offset stays free), solved by cyclic coordinate
// descent on the same normal equations starting from the clamped unconstrained solution.
#pragma once

#include "core/status.h"
#include "mixture/mixture.h"
#include "mixture/samples.h"

namespace sphc::mixture {

struct LsqOptions {
  bool nonneg = false;
  bool offset = true;
  int threads = 1;
};

Status fit_amplitudes(Mixture& mixture, const FitSamples& samples, const LsqOptions& options);

// The pixel-weighted RMSE of the mixture over the samples (over channels too).
double sample_rmse(const Mixture& mixture, const FitSamples& samples, int threads);

}  // namespace sphc::mixture
