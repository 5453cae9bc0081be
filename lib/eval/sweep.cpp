#include "eval/sweep.h"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <random>
#include <thread>

#include "codec/codec.h"
#include "codec/encode.h"
#include "core/parallel.h"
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
  auto worker = [&] {
    for (size_t c = next++; c < cells.size(); c = next++) {
      const Cell& cell = cells[c];
      SweepRow row = evaluate_row(inputs[cell.input], options.specs[cell.spec], options.budgets[cell.budget], options,
                                  threads);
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
