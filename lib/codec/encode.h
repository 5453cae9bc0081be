// The encode pipeline: build a model for a spec and budget, fit it to a target, serialize it,
// and measure it against the input at the input's own pixel centres.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "image/spherical_image.h"
#include "metrics/metrics.h"
#include "model/model.h"

namespace sphc {

struct EncodeOptions {
  std::string spec = "cube";
  ModelContext context;  // channels are taken from the image
  FitOptions fit;
  bool measure = true;   // compute metrics against the input
};

struct EncodeResult {
  std::unique_ptr<Model> model;
  std::vector<uint8_t> blob;
  FitSummary summary;
  std::string spec;           // resolved
  size_t payload_bytes = 0;
  double encode_seconds = 0;  // model construction, fit and serialization
  Metrics metrics;            // valid when options.measure
};

Result<EncodeResult> encode_image(const SphericalImage& image, const EncodeOptions& options);

// The model evaluated at every pixel centre of `layout` (same geometry, size, channels).
SphericalImage render_like(const Model& model, const SphericalImage& layout, int threads);
// The model rendered into a fresh image of the given geometry.
SphericalImage render(const Model& model, ImageGeometry geometry, int width, int height, int threads);

}  // namespace sphc
