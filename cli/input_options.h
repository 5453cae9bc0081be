// Options shared by the subcommands that read spherical images.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "image/io.h"

namespace sphc::cli {

struct ImageInputOptions {
  std::string layout = "auto";
  bool fix_nonfinite = false;

  void add_to(CLI::App& app) {
    app.add_option("--layout", layout, "input layout: auto|faces|hcross|vcross|hstrip|vstrip|equirect")
        ->capture_default_str();
    app.add_flag("--fix-nonfinite", fix_nonfinite,
                 "replace NaN texels by 0 and +-Inf by the largest finite value (default: refuse the file)");
  }
  Result<ReadOptions> read_options() const {
    ReadOptions r;
    const auto l = layout_from_string(layout);
    if (!l) return Status::Invalid("--layout " + layout + ": unknown layout");
    r.layout = *l;
    r.non_finite = fix_nonfinite ? NonFinite::kReplace : NonFinite::kError;
    return r;
  }
};

}  // namespace sphc::cli
