// Expectation maximization for lobe mixtures (survey Sec. 5.5), weighted by the function:
// each sample s carries the mass m_s = max(luminance_s, 0) * solid angle_s (samples.h), so EM
// fits the densities D_i to f as a distribution; negative texels carry no mass. RGB maps
// share the lobe geometry fitted on luminance; amplitudes come from least squares afterwards.
//
// E-step (Eq. 21) in log space: h_si = w_i D_i(d_s) / sum_k w_k D_k(d_s), parallel over fixed
// chunks of samples. Sparse (survey Sec. 5.5.5): a lobe whose cheap upper bound
// (kernels.h log_d_bound) is e^-40 below the sample's largest term gets h_si = 0 without
// its exact density, and the M-step sums over the non-zero h_si only; e^-40 is below the
// rounding of the sums, so the fit is the dense EM's. M-step per lobe (parallel over lobes, each a fixed sum over samples):
// centre = normalized weighted mean (5.5.2); anisotropic frames from the eigenvectors of the
// tangent-plane scatter of S_i (5.5.3); sharpness by each kernel's estimate (em.cpp lists
// them and their derivations; docs/errata.md records where they differ from the survey).
//
// Degenerate components are detected after each M-step and re-seeded: a lobe that lost its
// mass (n_i < 1e-9 of the total), whose mean direction vanished, whose parameters are not
// finite, or (hemisphere) whose centre drifted below the horizon (the NDF failure of survey
// Sec. 6.2) is moved to the sample with the largest positive residual f_s / F - mixture(d_s)
// (the next largest for the next degenerate lobe), with the width of the sample spacing
// times 4 and the mean weight. Sharpness is capped where a lobe would collapse onto a single
// sample (seeding.h max_sharpness).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "mixture/mixture.h"
#include "mixture/samples.h"

namespace sphc::mixture {

struct EmOptions {
  int max_iterations = 100;
  double tolerance = 1e-6;  // relative change of the log-likelihood
  int threads = 1;
  // A uniform component for the model's constant offset (weight fitted like the lobes').
  bool background = true;
};

struct EmResult {
  int iterations = 0;
  int reseeded = 0;
  double log_likelihood = 0;  // per unit mass
  bool converged = false;
};

// Runs EM from `lobes` (mixture weights start uniform) and writes the result back.
EmResult run_em(KernelType kernel, std::vector<Lobe>& lobes, const FitSamples& samples, const std::vector<double>& mass,
                const EmOptions& options);

// One M-step's sharpness estimate for a single lobe from weighted samples (exposed for the
// per-kernel recovery tests). `weights` are m_s h_si; the frame comes from the data.
Lobe m_step_lobe(KernelType kernel, std::span<const Vec3> directions, std::span<const double> weights,
                 double max_u1, bool* degenerate);

}  // namespace sphc::mixture
