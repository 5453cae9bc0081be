// Runs the sphc binary for CLI tests and captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace sphc::test {

struct RunResult {
  int code = -1;
  std::string out, err;
};

// A fresh folder under the system temp dir, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("sphc-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs a shell command line as is, with stdin from /dev/null.
inline RunResult run_command(const std::string& command) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const std::string out = (dir / ("sphc-out-" + tag)).string(), err = (dir / ("sphc-err-" + tag)).string();
  const std::string cmd = command + " >" + out + " 2>" + err + " </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

// `args` is appended to the binary path as is (quote paths with spaces yourself); `environment`
// ("NAME=value ...") is set for this run only.
inline RunResult run_sphc(const std::string& args, const std::string& environment = "") {
  return run_command((environment.empty() ? "" : environment + " ") + std::string(SPHC_BINARY) + " " + args);
}

inline std::string source_path(const std::string& relative) { return std::string(SPHC_SOURCE_DIR) + "/" + relative; }
inline std::string shared_data(const std::string& relative) {
  return std::string(SPHC_SOURCE_DIR) + "/../shared/data/" + relative;
}
inline bool exists(const std::string& p) { return std::filesystem::exists(p); }

}  // namespace sphc::test
