// Fitting a basis to a target (survey Eq. 9): projection by quadrature over the target's own
// samples, or least squares where the basis (or the domain) is not orthogonal.
//
// Both return coefficients laid out [i * channels + channel] in double precision. Work is cut
// into chunks whose size depends only on the sample and basis counts, and partial sums are
// combined in chunk order (core/parallel.h): bit-identical results for any thread count.
#pragma once

#include <vector>

#include "core/status.h"
#include "model/model.h"
#include "poly/basis.h"
#include "target/target.h"

namespace sphc {

// c_i = sum over samples s of Omega_s b_i(d_s) f(d_s) (solid-angle weights of Target). Exact
// coefficients of an orthonormal basis up to the quadrature error of the pixel grid. A
// separable basis on an equirect target is summed row by row (Fourier sums per row, see the
// .cpp): the same sum over every texel in another order, so it agrees with the per-texel path
// to rounding.
std::vector<double> project_onto_basis(const Basis& basis, const Target& target, int threads);

// argmin_c sum_s Omega_s (f(d_s) - sum_i c_i b_i(d_s))^2, i.e. the coefficients minimizing the
// solid-angle weighted RMSE on the samples: the normal equations G c = B f with the Gram matrix
// G = sum_s Omega_s b(d_s) b(d_s)^T, solved by LDLT with a ridge of 1e-12 mean(diag G) so that
// a rank-deficient sample set (e.g. too few samples for the bands) still gives a finite answer.
// Adds the reciprocal condition estimate of G to summary->notes.
Result<std::vector<double>> least_squares_onto_basis(const Basis& basis, const Target& target, int threads,
                                                     FitSummary* summary);

}  // namespace sphc
