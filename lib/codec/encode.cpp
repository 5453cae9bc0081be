#include "codec/encode.h"

#include <chrono>

#include "codec/codec.h"
#include "core/parallel.h"
#include "model/registry.h"
#include "target/target.h"

namespace sphc {

Result<EncodeResult> encode_image(const SphericalImage& image, const EncodeOptions& options) {
  ModelContext context = options.context;
  context.channels = image.channels();
  const auto start = std::chrono::steady_clock::now();
  auto model = Registry::instance().create(options.spec, context);
  if (!model.ok()) return model.status();
  const Target target(image, context.domain, options.fit.threads);
  if (target.size() == 0) return Status::BadImage("no pixel lies in the " + std::string(to_string(context.domain)));
  EncodeResult result;
  SPHC_RETURN_IF_ERROR(model.value()->fit(target, options.fit, &result.summary));
  result.blob = encode_blob(*model.value());
  result.encode_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.payload_bytes = model_payload_size(*model.value());
  result.spec = model.value()->spec();
  if (context.budget != 0 && result.blob.size() > context.budget) {
    return Status::Invalid(result.spec + " produced " + std::to_string(result.blob.size()) +
                           " bytes, over the budget of " + std::to_string(context.budget));
  }
  if (options.measure) {
    // Measure what a user gets back: the decoded blob, not the in-memory model (they differ
    // in f16 storage).
    auto decoded = decode_blob(result.blob);
    if (!decoded.ok()) return Status::Numerical("the encoded blob does not decode: " + decoded.status().message());
    const SphericalImage back = render_like(*decoded->model, image, options.fit.threads);
    auto metrics = compare_images(image, back, context.domain, options.fit.threads);
    if (!metrics.ok()) return metrics.status();
    result.metrics = metrics.value();
  }
  result.model = std::move(model.value());
  return result;
}

SphericalImage render_like(const Model& model, const SphericalImage& layout, int threads) {
  SphericalImage out = layout.geometry() == ImageGeometry::kCube
                           ? SphericalImage::cube(layout.width(), model.channels())
                           : SphericalImage::equirect(layout.width(), layout.height(), model.channels());
  const size_t n = out.pixel_count();
  const size_t chunk = 4096;
  parallel_chunks(n, chunk, threads, [&](size_t begin, size_t end, size_t) {
    std::vector<Vec3> dirs(end - begin);
    for (size_t p = begin; p < end; ++p) dirs[p - begin] = out.pixel_direction(p);
    model.eval_batch(dirs, out.pixel(begin));
  });
  return out;
}

SphericalImage render(const Model& model, ImageGeometry geometry, int width, int height, int threads) {
  const SphericalImage layout = geometry == ImageGeometry::kCube ? SphericalImage::cube(width, 1)
                                                                 : SphericalImage::equirect(width, height, 1);
  return render_like(model, layout, threads);
}

}  // namespace sphc
