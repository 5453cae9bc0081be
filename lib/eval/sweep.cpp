#include "eval/sweep.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <random>
#include <thread>

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "codec/codec.h"
#include "codec/encode.h"
#include "core/parallel.h"
#include "eval/report.h"
#include "metrics/metrics.h"
#include "model/registry.h"

namespace sphc::eval {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

ModelContext context_for(const SweepOptions& options, size_t budget, int channels) {
  ModelContext context;
  context.domain = options.domain;
  context.precision = options.precision;
  context.budget = budget;
  context.channels = channels;
  return context;
}

// Mean time of one eval() over the direction set. Each trial repeats the set until min_seconds
// have passed (the clock's resolution does not matter for fast models); the fastest of
// kTrials is kept, since interference from other processes only ever adds time.
double time_lookup_ns(const Model& model, const std::vector<Vec3>& directions, double min_seconds) {
  constexpr int kTrials = 5;
  if (directions.empty()) return 0;
  std::vector<float> out(static_cast<size_t>(model.channels()));
  float sink = 0;
  double best = INFINITY;
  for (int trial = 0; trial < kTrials; ++trial) {
    size_t evaluations = 0;
    const auto start = std::chrono::steady_clock::now();
    double elapsed = 0;
    do {
      for (const Vec3& d : directions) {
        model.eval(d, out.data());
        sink += out[0];
      }
      evaluations += directions.size();
      elapsed = seconds_since(start);
    } while (elapsed < min_seconds);
    best = std::min(best, elapsed * 1e9 / static_cast<double>(evaluations));
  }
  // Keeps the loop from being optimized away.
  static std::atomic<float> keep{0};
  keep.store(sink, std::memory_order_relaxed);
  return best;
}

struct Measured {
  EncodeResult encoded;
  Metrics metrics;
  double decode_s = 0;
  std::unique_ptr<Model> decoded;
};

Result<Measured> encode_and_measure(const SphericalImage& image, const std::string& spec, const ModelContext& context,
                                    uint64_t seed, int threads) {
  EncodeOptions encode;
  encode.spec = spec;
  encode.context = context;
  encode.fit.threads = threads;
  encode.fit.seed = seed;
  encode.measure = false;  // measured below from the decoded blob, timing the decode on the way
  auto encoded = encode_image(image, encode);
  if (!encoded.ok()) return encoded.status();
  Measured m;
  m.encoded = std::move(encoded.value());
  const auto start = std::chrono::steady_clock::now();
  auto decoded = decode_blob(m.encoded.blob);
  if (!decoded.ok()) return Status::Numerical("the encoded blob does not decode: " + decoded.status().message());
  const SphericalImage back = render_like(*decoded->model, image, threads);
  m.decode_s = seconds_since(start);
  auto metrics = compare_images(image, back, context.domain, threads);
  if (!metrics.ok()) return metrics.status();
  m.metrics = metrics.value();
  m.decoded = std::move(decoded->model);
  return m;
}

}  // namespace

std::string dataset_of(const std::string& path) {
  std::filesystem::path p(path);
  if (p.filename().empty()) p = p.parent_path();  // "bunny/" names the folder bunny
  std::filesystem::path parent = p.parent_path();
  if (parent.empty()) return ".";
  if (parent.filename().empty()) parent = parent.parent_path();
  const std::string name = parent.filename().string();
  return name.empty() ? parent.string() : name;
}

const char* to_string(RowStatus status) {
  switch (status) {
    case RowStatus::kOk: return "ok";
    case RowStatus::kSkipped: return "skipped";
    case RowStatus::kFailed: return "failed";
    case RowStatus::kTimedOut: return "timeout";
  }
  return "failed";
}

Status validate(const SweepOptions& options) {
  if (options.specs.empty()) return Status::Invalid("no model spec. Violated constraint: at least one -m");
  if (options.budgets.empty()) return Status::Invalid("no budget. Violated constraint: at least one -b");
  for (const size_t b : options.budgets) {
    if (b == 0) return Status::Invalid("budget 0. Violated constraint: budget > 0");
  }
  if (options.restarts < 1) return Status::Invalid("restarts = " + std::to_string(options.restarts) + ". Violated constraint: restarts >= 1");
  if (options.jobs < 1) return Status::Invalid("jobs = " + std::to_string(options.jobs) + ". Violated constraint: jobs >= 1");
  if (options.lookup_directions < 1) return Status::Invalid("lookup_directions must be >= 1");
  const size_t largest = *std::max_element(options.budgets.begin(), options.budgets.end());
  for (const std::string& spec : options.specs) {
    // One channel is the smallest configuration of every model: if that does not build at the
    // largest budget, no row of this spec can.
    auto model = Registry::instance().create(spec, context_for(options, largest, 1));
    if (!model.ok()) return model.status().WithContext("-m " + spec);
  }
  return Status::Ok();
}

std::vector<Vec3> lookup_directions(int n, Domain domain) {
  std::mt19937_64 rng(0x5eed5eedULL);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Vec3> dirs;
  dirs.reserve(static_cast<size_t>(std::max(n, 0)));
  for (int i = 0; i < n; ++i) {
    // Uniform on the sphere (Archimedes): z uniform in [-1, 1], azimuth uniform.
    const double z = 2 * uniform(rng) - 1, phi = kTwoPi * uniform(rng);
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    dirs.push_back(Vec3{r * std::cos(phi), r * std::sin(phi), domain == Domain::kHemisphere ? std::abs(z) : z});
  }
  return dirs;
}

SweepRow evaluate_row(const SweepInput& input, const std::string& spec, size_t budget, const SweepOptions& options,
                      int threads) {
  SweepRow row;
  row.input = input.name;
  row.dataset = input.dataset;
  row.spec = spec;
  row.budget = budget;
  if (!input.image) {
    row.error = input.read_error.empty() ? "no image" : input.read_error;
    return row;
  }
  const SphericalImage& image = *input.image;
  const ModelContext context = context_for(options, budget, image.channels());
  // validate() showed that the spec builds at the largest budget; a spec that does not build
  // at this one has no configuration this small.
  if (auto probe = Registry::instance().create(spec, context); !probe.ok()) {
    row.status = RowStatus::kSkipped;
    row.error = probe.status().message();
    return row;
  }
  auto first = encode_and_measure(image, spec, context, 0, threads);
  if (!first.ok()) {
    row.error = first.status().message();
    return row;
  }
  const Measured& m = first.value();
  row.model = m.encoded.spec;
  row.bytes = m.encoded.blob.size();
  row.payload_bytes = m.encoded.payload_bytes;
  row.rmse = m.metrics.rmse;
  row.rmse_sa = m.metrics.rmse_sa;
  row.ssim = m.metrics.ssim;
  row.encode_s = m.encoded.encode_seconds;
  row.decode_s = m.decode_s;
  row.fit_method = m.encoded.summary.method;
  row.fit_termination = m.encoded.summary.termination;
  row.lookup_ns = time_lookup_ns(*m.decoded, lookup_directions(options.lookup_directions, options.domain),
                                 options.lookup_min_seconds);
  if (options.restarts > 1) {
    std::vector<double> rmse = {row.rmse};
    for (int seed = 1; seed < options.restarts; ++seed) {
      auto again = encode_and_measure(image, spec, context, static_cast<uint64_t>(seed), threads);
      if (!again.ok()) {
        row.error = "seed " + std::to_string(seed) + ": " + again.status().message();
        return row;
      }
      rmse.push_back(again->metrics.rmse);
    }
    row.restarts = RestartStats{options.restarts, five_numbers(rmse)};
  }
  row.status = RowStatus::kOk;
  return row;
}

namespace {

// evaluate_row in a child process (fork: the image is shared copy-on-write, nothing is read
// again), its row sent back as JSON through a pipe; the child is killed at the deadline.
SweepRow evaluate_row_capped(const SweepInput& input, const std::string& spec, size_t budget, const SweepOptions& options,
                             int threads, double cap_s) {
  SweepRow row;
  row.input = input.name;
  row.dataset = input.dataset;
  row.spec = spec;
  row.budget = budget;
  int fds[2];
  if (pipe(fds) != 0) {
    row.error = "cannot create a pipe for the row process";
    return row;
  }
  const auto start = std::chrono::steady_clock::now();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    row.error = "cannot fork the row process";
    return row;
  }
  if (pid == 0) {
    // Dies with the sweep: an interrupted eval leaves no row process behind.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(4);  // the parent was gone before the line above
    close(fds[0]);
    const std::string text = row_to_json(evaluate_row(input, spec, budget, options, threads)).dump();
    size_t sent = 0;
    while (sent < text.size()) {
      const ssize_t n = write(fds[1], text.data() + sent, text.size() - sent);
      if (n <= 0) _exit(3);
      sent += static_cast<size_t>(n);
    }
    _exit(0);  // no atexit handlers or static destructors of the parent's state
  }
  close(fds[1]);
  std::string text;
  bool timed_out = false;
  char buf[65536];
  while (true) {
    const double left = cap_s - seconds_since(start);
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, static_cast<int>(std::ceil(std::min(left, 3600.0) * 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;  // the deadline is checked above
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // end of the child's output
    text.append(buf, static_cast<size_t>(n));
  }
  close(fds[0]);
  if (timed_out) kill(pid, SIGKILL);
  int wstatus = 0;
  while (waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    char message[96];
    std::snprintf(message, sizeof message, "timed out after %.3g s (%s)", cap_s,
                  cap_s < options.row_timeout_s || options.row_timeout_s <= 0 ? "--time-budget" : "--row-timeout");
    row.status = RowStatus::kTimedOut;
    row.error = message;
    return row;
  }
  const auto parsed = nlohmann::json::parse(text, nullptr, false);
  if (!parsed.is_discarded()) {
    auto rows = rows_from_json(nlohmann::json{{"rows", nlohmann::json::array({parsed})}});
    if (rows.ok() && rows->size() == 1) return std::move(rows.value()[0]);
  }
  row.error = WIFSIGNALED(wstatus) ? "the row process died of signal " + std::to_string(WTERMSIG(wstatus))
                                   : "the row process ended without a result (exit " + std::to_string(WEXITSTATUS(wstatus)) + ")";
  return row;
}

}  // namespace

std::vector<SweepRow> run_sweep(const std::vector<SweepInput>& inputs, const SweepOptions& options,
                                const RowCallback& on_row) {
  struct Cell {
    size_t input, spec, budget;
  };
  std::vector<Cell> cells;
  for (size_t i = 0; i < inputs.size(); ++i) {
    for (size_t s = 0; s < options.specs.size(); ++s) {
      for (size_t b = 0; b < options.budgets.size(); ++b) cells.push_back({i, s, b});
    }
  }
  std::vector<SweepRow> rows(cells.size());
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(cells.size())));
  const int threads = options.threads > 0 ? options.threads : std::max(1, resolve_threads(0) / jobs);
  std::mutex mutex;
  std::atomic<size_t> next{0};
  const auto sweep_start = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (size_t c = next++; c < cells.size(); c = next++) {
      const Cell& cell = cells[c];
      const SweepInput& input = inputs[cell.input];
      const std::string& spec = options.specs[cell.spec];
      const size_t budget = options.budgets[cell.budget];
      double cap = options.row_timeout_s;
      bool started = true;
      if (options.time_budget_s > 0) {
        const double left = options.time_budget_s - seconds_since(sweep_start);
        started = left > 0;
        cap = cap > 0 ? std::min(cap, left) : left;
      }
      SweepRow row;
      if (!started) {
        row.input = input.name;
        row.dataset = input.dataset;
        row.spec = spec;
        row.budget = budget;
        row.status = RowStatus::kTimedOut;
        char message[96];
        std::snprintf(message, sizeof message, "not started: the sweep's %.3g s ran out (--time-budget)", options.time_budget_s);
        row.error = message;
      } else if (cap > 0 && input.image) {
        row = evaluate_row_capped(input, spec, budget, options, threads, cap);
      } else {
        row = evaluate_row(input, spec, budget, options, threads);
      }
      std::lock_guard<std::mutex> lock(mutex);
      rows[c] = std::move(row);
      if (on_row) on_row(c, rows[c]);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < jobs; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return rows;
}

}  // namespace sphc::eval
