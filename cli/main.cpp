// sphc: encode spherical functions into compact blobs at a byte budget, decode them, and
// report how good and how fast that was. One file per subcommand.
#include <spdlog/spdlog.h>

#include <string>

#include "cli/common.h"
#include "format/blob.h"

int main(int argc, char** argv) {
  using namespace sphc::cli;
  CLI::App app{"sphc: compress spherical functions (environment maps, light probes, NDFs) at a byte budget"};
  app.require_subcommand(1);
  app.fallthrough();  // -q and -v may follow the subcommand
  // The newest blob format this build writes (format/blob.h), not a copy of it.
  app.set_version_flag("--version", "sphc 0.1.0 (blob format version " + std::to_string(sphc::format::kFormatVersion) + ")");
  GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "only errors on stderr");
  app.add_flag("-v,--verbose", global.verbose, "more detail on stderr (-vv: even more)");

  const std::vector<Command> commands = {
      add_encode_command(app, global), add_decode_command(app, global), add_info_command(app, global),
      add_models_command(app, global), add_metrics_command(app, global), add_eval_command(app, global),
      add_formats_command(app, global),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  setup_logging(global);
  for (const Command& command : commands) {
    if (command.app->parsed()) return command.run();
  }
  return kExitUsage;
}
