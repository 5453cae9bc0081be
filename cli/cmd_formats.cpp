// sphc formats: which image formats this sphc reads and writes, and where the OpenImageIO
// module behind every format but EXR was found (an installed sphc that cannot find it says so
// here, with the places tried, instead of on the first non-EXR file of a batch).
#include <iostream>

#include "cli/common.h"
#include "image/oiio_module.h"

namespace sphc::cli {
namespace {

struct FormatsCommandOptions {
  bool json = false;
};

int run_formats(const FormatsCommandOptions& o) {
  const Result<std::string> module = oiio_module_path();
  if (o.json) {
    nlohmann::json j;
    j["exr"] = "built in";
    j["oiio_module"] = module ? nlohmann::json(module.value()) : nlohmann::json(nullptr);
    if (!module) j["oiio_module_error"] = module.status().message();
    print_json(j, false);
  } else {
    std::cout << "EXR: built in (OpenEXR)\n";
    if (module) std::cout << "every other format OpenImageIO reads (HDR, PFM, PNG, JPEG, TIFF, WebP, ...): " << module.value() << "\n";
    else std::cout << "other formats: unavailable: " << module.status().message() << "\n";
  }
  return module ? kExitOk : kExitFailed;
}

}  // namespace

Command add_formats_command(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<FormatsCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "formats", "the image formats this sphc reads and writes, and where its OpenImageIO module is (exit 1 when missing)");
  sub->add_flag("--json", o->json, "JSON on stdout: exr, oiio_module (path or null), oiio_module_error");
  return {sub, [o] { return run_formats(*o); }};
}

}  // namespace sphc::cli
