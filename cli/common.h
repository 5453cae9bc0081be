// What every subcommand shares: exit codes, logging set-up, the progress bar, JSON output.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"

namespace sphc::cli {

// Exit codes: 0 success, 1 a file failed or a threshold was exceeded, 2 usage or setup error.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitUsage = 2;

struct GlobalOptions {
  bool quiet = false;
  int verbose = 0;
};

void setup_logging(const GlobalOptions& options);

// A throttled progress bar on stderr, drawn only when stderr is a terminal and not quiet.
class Progress {
 public:
  Progress(std::string label, size_t total, bool enabled);
  ~Progress();
  void advance(size_t by = 1);
  // Erases the bar so that a log line can be printed; the next advance() redraws it.
  void clear();
  void finish();

 private:
  void draw(bool force);
  std::string label_;
  size_t total_, done_ = 0;
  bool enabled_;
  double last_draw_ = -1;
  std::mutex mutex_;
};

bool stderr_is_terminal();

// Prints one JSON value on stdout (a line of JSON Lines when compact).
void print_json(const nlohmann::json& j, bool compact);

// Formats bytes and seconds for summary lines.
std::string human_bytes(size_t bytes);
std::string human_seconds(double seconds);

// Each subcommand registers itself and its options on `app` and returns the function that
// runs it once parsed; the options live in the closure.
struct Command {
  CLI::App* app;
  std::function<int()> run;
};
Command add_encode_command(CLI::App& app, const GlobalOptions& global);
Command add_formats_command(CLI::App& app, const GlobalOptions& global);
Command add_decode_command(CLI::App& app, const GlobalOptions& global);
Command add_info_command(CLI::App& app, const GlobalOptions& global);
Command add_models_command(CLI::App& app, const GlobalOptions& global);
Command add_metrics_command(CLI::App& app, const GlobalOptions& global);
Command add_eval_command(CLI::App& app, const GlobalOptions& global);

}  // namespace sphc::cli
