// sphc decode: a blob back to an image, in the layout of a reference input or a given one.
#include <spdlog/spdlog.h>

#include "cli/common.h"
#include "cli/input_options.h"
#include "codec/codec.h"
#include "codec/encode.h"
#include "core/parallel.h"
#include "image/io.h"

namespace sphc::cli {
namespace {

struct DecodeCommandOptions {
  std::string blob;
  std::string output;
  std::string like;
  std::string layout;
  int size = 0;
  int threads = 0;
  ImageInputOptions image;
};

int run_decode(const DecodeCommandOptions& o) {
  if (o.like.empty() == o.layout.empty()) {
    spdlog::error("give either --like IMAGE or --layout L --size N");
    return kExitUsage;
  }
  auto bytes = read_file(o.blob);
  if (!bytes.ok()) { spdlog::error("{}", bytes.status().message()); return kExitFailed; }
  auto decoded = decode_blob(bytes.value());
  if (!decoded.ok()) { spdlog::error("{}: {}", o.blob, decoded.status().message()); return kExitFailed; }
  const Model& model = *decoded->model;
  const int threads = resolve_threads(o.threads);

  Status written;
  if (!o.like.empty()) {
    auto read = o.image.read_options();
    if (!read.ok()) { spdlog::error("{}", read.status().message()); return kExitUsage; }
    auto like = read_spherical_image(o.like, read.value());
    if (!like.ok()) { spdlog::error("{}", like.status().message()); return kExitFailed; }
    const SphericalImage out = render_like(model, like->image, threads);
    written = write_spherical_image(out, o.output, like->source.layout, &like->source);
  } else {
    const auto layout = layout_from_string(o.layout);
    if (!layout || *layout == Layout::kAuto) { spdlog::error("--layout {}: unknown layout", o.layout); return kExitUsage; }
    if (o.size < 2) { spdlog::error("--size {}: give a face size (equirect: height) of at least 2", o.size); return kExitUsage; }
    const SphericalImage out = *layout == Layout::kEquirect
                                   ? render(model, ImageGeometry::kEquirect, 2 * o.size, o.size, threads)
                                   : render(model, ImageGeometry::kCube, o.size, o.size, threads);
    written = write_spherical_image(out, o.output, *layout);
  }
  if (!written.ok()) { spdlog::error("{}", written.message()); return kExitFailed; }
  spdlog::info("{} -> {}: {}", o.blob, o.output, model.spec());
  return kExitOk;
}

}  // namespace

Command add_decode_command(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<DecodeCommandOptions>();
  CLI::App* sub = app.add_subcommand("decode", "decode a blob into an image");
  sub->add_option("blob", o->blob, "the .sphc blob")->required();
  sub->add_option("-o,--output", o->output, "output image (faces: a folder)")->required();
  sub->add_option("--like", o->like, "write the layout, resolution and naming of this input image");
  sub->add_option("--layout", o->layout, "output layout: faces|hcross|vcross|hstrip|vstrip|equirect (cross = hcross)");
  sub->add_option("--size", o->size, "face size in texels (equirect: height; width is twice that)");
  sub->add_option("--threads", o->threads, "threads (default: all cores)");
  // Only the reading flag: --layout here names the output layout (ImageInputOptions would add
  // its own --layout for the input, a duplicate CLI11 refuses at start-up); --like is detected.
  sub->add_flag("--fix-nonfinite", o->image.fix_nonfinite,
                "--like: replace NaN texels by 0 and +-Inf by the largest finite value");
  return {sub, [o] { return run_decode(*o); }};
}

}  // namespace sphc::cli
