#include "cli/common.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <iostream>

namespace sphc::cli {

void setup_logging(const GlobalOptions& options) {
  auto logger = spdlog::stderr_color_mt("sphc");
  logger->set_pattern("%^%l%$: %v");
  if (options.quiet) logger->set_level(spdlog::level::err);
  else if (options.verbose >= 2) logger->set_level(spdlog::level::trace);
  else if (options.verbose == 1) logger->set_level(spdlog::level::debug);
  else logger->set_level(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

bool stderr_is_terminal() { return isatty(STDERR_FILENO) != 0; }

namespace {
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

Progress::Progress(std::string label, size_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled && stderr_is_terminal() && total > 1) {
  draw(true);
}

Progress::~Progress() { finish(); }

void Progress::advance(size_t by) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += by;
  draw(false);
}

void Progress::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!enabled_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  last_draw_ = -1;
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!enabled_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  enabled_ = false;
}

void Progress::draw(bool force) {
  if (!enabled_) return;
  const double t = now_seconds();
  if (!force && last_draw_ >= 0 && t - last_draw_ < 0.1 && done_ < total_) return;  // at most ten redraws a second
  last_draw_ = t;
  const int width = 30;
  const int filled = total_ ? static_cast<int>(width * done_ / total_) : 0;
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "\r%s [%s] %zu/%zu", label_.c_str(), bar.c_str(), done_, total_);
  std::fflush(stderr);
}

void print_json(const nlohmann::json& j, bool compact) {
  std::cout << (compact ? j.dump() : j.dump(2)) << "\n";
  std::cout.flush();
}

std::string human_bytes(size_t bytes) {
  char buf[32];
  if (bytes < 10000) std::snprintf(buf, sizeof buf, "%zu B", bytes);
  else if (bytes < 10000000) std::snprintf(buf, sizeof buf, "%.1f KB", bytes / 1024.0);
  else std::snprintf(buf, sizeof buf, "%.1f MB", bytes / (1024.0 * 1024.0));
  return buf;
}

std::string human_seconds(double seconds) {
  char buf[32];
  if (seconds < 1e-3) std::snprintf(buf, sizeof buf, "%.0f us", seconds * 1e6);
  else if (seconds < 1) std::snprintf(buf, sizeof buf, "%.0f ms", seconds * 1e3);
  else std::snprintf(buf, sizeof buf, "%.2f s", seconds);
  return buf;
}

}  // namespace sphc::cli
