// Fitting every mixture parameter with Ceres (survey Sec. 5.4): residuals
// sqrt(pixels_s) (offset_c + sum_i a_ic G_i(d_s) - f_sc) over the samples and channels,
// Levenberg-Marquardt on (theta, phi, [psi], u1, [u2]) per lobe, the amplitudes and the offset.
// Jacobians are exact: each lobe's G is differentiated with ceres::Jet (autodiff of the
// templated kernels.h), the amplitudes and offset enter linearly.
//   all          every parameter in one problem (amplitudes start from least squares)
//   interleaved  the survey's alternative: rounds of Ceres on the geometry with fixed
//                amplitudes, each followed by linear least squares for the amplitudes
// Ceres runs single-threaded so that the result does not depend on the thread count.
#pragma once

#include <functional>
#include <string>

#include "core/status.h"
#include "mixture/mixture.h"
#include "mixture/samples.h"
#include "model/model.h"

namespace sphc::mixture {

struct CeresFitOptions {
  bool interleaved = false;
  int max_iterations = 60;  // all: LM iterations; interleaved: total over the rounds
  int rounds = 10;
  bool nonneg = false;
  int threads = 1;  // for the least-squares steps
  std::function<void(double)> progress_fraction;  // interleaved: after each round
};

Status fit_ceres(Mixture& mixture, const FitSamples& samples, const CeresFitOptions& options, FitSummary* summary);

// Largest difference between the cost function's Jacobian and central differences of its
// residuals, relative to max(1, |J|), over the first `count` samples (for the tests).
double ceres_jacobian_error(const Mixture& mixture, const FitSamples& samples, size_t count);

}  // namespace sphc::mixture
