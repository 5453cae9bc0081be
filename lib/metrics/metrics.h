// Error metrics of the survey (Sec. 2.2), computed over the pixel centres S of a reference image
// restricted to a domain, averaged over channels.
//   rmse     sqrt(mean over S and channels of (f - f')^2), exactly the survey's definition
//   rmse_sa  the same weighted by each pixel's solid angle: the L2 norm on the sphere divided by
//            the domain's solid angle, independent of the input's layout
//   ssim     the survey's spherical SSIM: 32 directions in a cone of 2 degrees total opening
//            around each sample, Gaussian weights exp(-(c3 * angle)^2), c1 = 0.02, c2 = 0.018,
//            c3 = 100 (angle in radians)
#pragma once

#include <vector>

#include "core/sphere.h"
#include "core/status.h"
#include "image/spherical_image.h"

namespace sphc {

struct Metrics {
  double rmse = 0;
  double rmse_sa = 0;
  double ssim = 1;
};

struct SsimParameters {
  int directions = 32;
  double cone_opening_deg = 2.0;  // total opening angle
  double c1 = 0.02, c2 = 0.018, c3 = 100.0;
};

// Compares `test` against `reference`; both must have the same layout (same_layout()).
Result<Metrics> compare_images(const SphericalImage& reference, const SphericalImage& test, Domain domain,
                               int threads = 1, const SsimParameters& ssim = {});

// The SSIM sampling pattern: unit directions in the local frame of +z (uniform in solid angle
// over the cone, golden-ratio spiral), with their Gaussian weights.
struct SsimPattern {
  std::vector<Vec3> directions;
  std::vector<double> weights;
};
SsimPattern ssim_pattern(const SsimParameters& p);

}  // namespace sphc
