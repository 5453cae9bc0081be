// sphc encode: inputs (files, or folders of six faces) to blobs at a byte budget.
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>

#include "cli/common.h"
#include "cli/input_options.h"
#include "codec/encode.h"
#include "core/parallel.h"
#include "image/io.h"
#include "model/registry.h"

namespace sphc::cli {
namespace {

namespace fs = std::filesystem;

struct EncodeCommandOptions {
  std::vector<std::string> inputs;
  std::string model = "cube";
  size_t budget = 0;
  std::string output, output_dir;
  std::string domain = "sphere";
  std::string precision = "f32";
  bool json = false;
  int jobs = 1;
  int threads = 0;
  uint64_t seed = 0;
  bool no_metrics = false;
  ImageInputOptions image;
};

struct Row {
  std::string input, output;
  bool ok = false;
  std::string error;
  EncodeResult result;
  double read_seconds = 0;
};

// "sky.exr" -> "sky", "skybox_dir/" -> "skybox_dir".
std::string stem_of(const std::string& input) {
  fs::path p(input);
  if (p.filename().empty()) p = p.parent_path();
  return p.stem().string();
}

nlohmann::json row_json(const Row& row, const EncodeCommandOptions& o) {
  nlohmann::json j;
  j["input"] = row.input;
  j["output"] = row.output;
  if (!row.ok) {
    j["error"] = row.error;
    return j;
  }
  const EncodeResult& r = row.result;
  j["model"] = r.spec;
  j["budget"] = o.budget;
  j["bytes"] = r.blob.size();
  j["payload_bytes"] = r.payload_bytes;
  j["domain"] = o.domain;
  j["precision"] = o.precision;
  if (!o.no_metrics) {
    j["rmse"] = r.metrics.rmse;
    j["rmse_sa"] = r.metrics.rmse_sa;
    j["ssim"] = r.metrics.ssim;
  }
  j["encode_s"] = r.encode_seconds;
  j["fit"] = {{"method", r.summary.method}, {"termination", r.summary.termination},
              {"iterations", r.summary.iterations}};
  return j;
}

std::string summary_line(const Row& row, bool metrics) {
  const EncodeResult& r = row.result;
  std::string line = row.input + " -> " + row.output + ": " + human_bytes(r.blob.size()) + " " + r.spec;
  if (metrics) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " rmse %.4g ssim %.4f", r.metrics.rmse, r.metrics.ssim);
    line += buf;
  }
  return line + " in " + human_seconds(r.encode_seconds);
}

Row encode_one(const std::string& input, const std::string& output, const EncodeCommandOptions& o,
               const ReadOptions& read, const EncodeOptions& encode) {
  Row row;
  row.input = input;
  row.output = output;
  auto image = read_spherical_image(input, read);
  if (!image.ok()) {
    row.error = image.status().message();
    return row;
  }
  auto result = encode_image(image->image, encode);
  if (!result.ok()) {
    row.error = result.status().WithContext(input).message();
    return row;
  }
  const Status written = write_file_atomic(output, result->blob);
  if (!written.ok()) {
    row.error = written.message();
    return row;
  }
  row.result = std::move(result.value());
  row.ok = true;
  return row;
}

int run_encode(const EncodeCommandOptions& o) {
  const auto domain = domain_from_string(o.domain);
  const auto precision = format::precision_from_string(o.precision);
  auto read = o.image.read_options();
  if (!domain) { spdlog::error("--domain {}: expected sphere or hemi", o.domain); return kExitUsage; }
  if (!precision) { spdlog::error("--precision {}: expected f32 or f16", o.precision); return kExitUsage; }
  if (!read.ok()) { spdlog::error("{}", read.status().message()); return kExitUsage; }
  if (!o.output.empty() && o.inputs.size() > 1) {
    spdlog::error("-o names one output; use -O DIR for {} inputs", o.inputs.size());
    return kExitUsage;
  }
  if (!o.output_dir.empty()) {
    std::error_code ec;
    fs::create_directories(o.output_dir, ec);
    if (ec) { spdlog::error("{}: cannot create output folder: {}", o.output_dir, ec.message()); return kExitFailed; }
  }
  EncodeOptions encode;
  encode.spec = o.model;
  encode.context.domain = *domain;
  encode.context.precision = *precision;
  encode.context.budget = o.budget;
  encode.fit.seed = o.seed;
  encode.measure = !o.no_metrics;
  // A spec that no input could satisfy is a usage error, reported once before any file is read
  // (one channel is the smallest configuration of every model).
  ModelContext probe = encode.context;
  probe.channels = 1;
  if (auto model = Registry::instance().create(o.model, probe); !model.ok()) {
    spdlog::error("{}", model.status().message());
    return kExitUsage;
  }
  // Jobs share the cores: each job's fit gets an equal share of the threads.
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(o.inputs.size())));
  encode.fit.threads = o.threads > 0 ? o.threads : std::max(1, resolve_threads(0) / jobs);

  std::vector<std::string> outputs;
  for (const auto& input : o.inputs) {
    if (!o.output.empty()) outputs.push_back(o.output);
    else if (!o.output_dir.empty()) outputs.push_back((fs::path(o.output_dir) / (stem_of(input) + ".sphc")).string());
    else outputs.push_back((fs::path(input).parent_path().empty() ? fs::path(stem_of(input) + ".sphc")
                                                                   : fs::path(input).parent_path() / (stem_of(input) + ".sphc"))
                               .string());
  }

  const auto start = std::chrono::steady_clock::now();
  std::vector<Row> rows(o.inputs.size());
  std::vector<char> done(o.inputs.size(), 0);
  std::mutex print_mutex;
  size_t next_to_print = 0;
  Progress progress("encoding", o.inputs.size(), true);
  // Rows are printed in input order as soon as all earlier rows are done.
  auto flush_ready = [&] {
    while (next_to_print < rows.size() && done[next_to_print]) {
      const Row& row = rows[next_to_print++];
      if (o.json) print_json(row_json(row, o), true);
      if (row.ok) spdlog::info("{}", summary_line(row, !o.no_metrics));
      else spdlog::error("{}", row.error);
    }
  };
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i = next++; i < o.inputs.size(); i = next++) {
      Row row = encode_one(o.inputs[i], outputs[i], o, read.value(), encode);
      std::lock_guard<std::mutex> lock(print_mutex);
      rows[i] = std::move(row);
      done[i] = 1;
      progress.clear();
      flush_ready();
      progress.advance();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < jobs; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  progress.finish();

  size_t failed = 0, total_bytes = 0;
  for (const Row& row : rows) {
    if (!row.ok) ++failed;
    else total_bytes += row.result.blob.size();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (rows.size() > 1 || failed) {
    spdlog::info("encoded {} of {} inputs ({} failed), {} in all, {}", rows.size() - failed, rows.size(), failed,
                 human_bytes(total_bytes), human_seconds(seconds));
  }
  return failed ? kExitFailed : kExitOk;
}

}  // namespace

Command add_encode_command(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<EncodeCommandOptions>();
  CLI::App* sub = app.add_subcommand("encode", "encode spherical images into blobs within a byte budget");
  sub->add_option("inputs", o->inputs, "image files, or folders of six cube faces")->required();
  sub->add_option("-m,--model", o->model, "model spec NAME[:key=value,...], see `sphc models`")->capture_default_str();
  sub->add_option("-b,--budget", o->budget, "byte budget: the blob, header included, never exceeds it");
  sub->add_option("-o,--output", o->output, "output blob (one input)");
  sub->add_option("-O,--output-dir", o->output_dir, "output folder: <input stem>.sphc per input");
  sub->add_option("--domain", o->domain, "sphere|hemi (hemi: z >= 0)")->capture_default_str();
  sub->add_option("--precision", o->precision, "storage of floating-point parameters: f32|f16")->capture_default_str();
  sub->add_flag("--json", o->json, "one JSON object per input on stdout (JSON Lines)");
  sub->add_option("-j,--jobs", o->jobs, "inputs encoded in parallel")->capture_default_str()->check(CLI::Range(1, 256));
  sub->add_option("--threads", o->threads, "threads per fit (default: cores / jobs)")->check(CLI::Range(0, 256));
  sub->add_option("--seed", o->seed, "seed of randomized fitters")->capture_default_str();
  sub->add_flag("--no-metrics", o->no_metrics, "skip measuring rmse/ssim against the input");
  o->image.add_to(*sub);
  return {sub, [o] { return run_encode(*o); }};
}

}  // namespace sphc::cli
