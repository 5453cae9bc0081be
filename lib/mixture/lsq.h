// Linear least squares for the amplitudes of a mixture with fixed geometry (survey Sec. 5.3):
//   minimize sum_s pixels_s (f_sc - offset_c - sum_i a_ic G_i(d_s))^2   per channel c,
// i.e. the per-pixel RMSE of the metrics. The normal equations (A^T W A + eps I) x = A^T W b are
// accumulated in parallel over fixed chunks (deterministic) and solved by LDL^T; eps is a
// tiny ridge (1e-10 of the mean diagonal) that only decides lobes the samples cannot tell
// apart (the survey's regularized variant with a negligible epsilon).
// nonneg: amplitudes constrained to >= 0 (the offset stays free), solved by cyclic coordinate
// descent on the same normal equations starting from the clamped unconstrained solution.
#pragma once

#include <Eigen/Dense>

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

// The normal equations fit_amplitudes solves, kept for encoders that compare many amplitude
// sets (and subsets of lobes) for one geometry without another pass over the samples: the
// pixel-weighted squared error of amplitudes X (m x channels, lobe rows then the offset row) is
//   E(X) = value_energy - 2 tr(X^T rhs) + tr(X^T gram X),
// exact up to the dropped negligible kernel values.
struct AmplitudeSystem {
  Eigen::MatrixXd gram;      // m x m, symmetric; m = lobes + 1 when there is an offset (last)
  Eigen::MatrixXd rhs;       // m x channels
  double value_energy = 0;   // sum_s pixels_s |f_s|^2 over channels
  double weight = 0;         // sum_s pixels_s * channels: E / weight is the mean squared error
  bool offset = true;
  double squared_error(const Eigen::MatrixXd& x) const;
  double rmse(const Eigen::MatrixXd& x) const;
  // The system of the lobes `keep` (increasing indices), with the offset if there is one.
  AmplitudeSystem subset(const std::vector<int>& keep) const;
};

AmplitudeSystem amplitude_system(const Mixture& mixture, const FitSamples& samples, bool offset, int threads);
// The least-squares amplitudes (m x channels) of the system: LDL^T with the tiny ridge, then
// the coordinate descent when nonneg (lobe rows >= 0, the offset free).
Result<Eigen::MatrixXd> solve_amplitudes(const AmplitudeSystem& system, bool nonneg);

// The pixel-weighted RMSE of the mixture over the samples (over channels too).
double sample_rmse(const Mixture& mixture, const FitSamples& samples, int threads);

}  // namespace sphc::mixture
