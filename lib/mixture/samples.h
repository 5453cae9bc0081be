// The sample sets the mixture fitters work on. A full-resolution target (up to millions of
// pixels) is aggregated into the cells of a cube grid: each cell keeps the solid-angle
// weighted mean direction and value of its pixels, its solid angle and its pixel count.
//   - EM (a density fit, Sec. 5.5) weights a cell by value * solid angle: the mass it holds.
//   - Least squares weights a cell by its pixel count, so that the fit minimizes the
//     per-pixel RMSE the metrics report (Sec. 2.2), not an area-weighted error.
// Aggregation keeps the energy of delta-like HDR peaks (a peak is averaged into its cell,
// never skipped as a strided subsample would).
#pragma once

#include <cstddef>
#include <vector>

#include "core/sphere.h"
#include "target/target.h"

namespace sphc::mixture {

struct FitSamples {
  int channels = 1;
  Domain domain = Domain::kSphere;
  std::vector<Vec3> directions;
  std::vector<double> values;       // size() * channels
  std::vector<double> solid_angle;  // steradians
  std::vector<double> pixels;       // target pixels aggregated into the sample
  size_t size() const { return directions.size(); }
  const double* value(size_t s) const { return values.data() + s * channels; }
  // Mean angular distance between neighbouring samples (radians), sqrt(area per sample).
  double spacing() const;
};

// Aggregates target samples into cube cells of face size `face` (the target itself when it
// has no more samples than cells). `peaks` > 0 keeps that many of the brightest samples
// (largest sum of squared channels) out of the cells, as samples of their own: a cell's mean
// hides how a sun of a few pixels varies inside it, which is most of the per-pixel error of
// such maps (blender-sunrise: 4 pixels hold 99.4 % of the sum of f^2).
FitSamples aggregate_samples(const Target& target, int face, size_t peaks = 0);
// The largest aggregation with at most max_samples samples (plus `peaks`).
FitSamples samples_at_most(const Target& target, size_t max_samples, size_t peaks = 0);

// Luminance of a linear value (Rec. 709 weights for 3 channels, the mean otherwise).
double luminance(const double* v, int channels);
double luminance(const float* v, int channels);
// EM weight of each sample: max(luminance, 0) * solid angle (negative texels carry no mass).
std::vector<double> em_masses(const FitSamples& samples);

}  // namespace sphc::mixture
