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
#include "eval/auto_select.h"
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
  // Auto-selection (eval/auto_select.h): -m auto, or any of these targets.
  std::optional<double> max_rmse, min_ssim;
  size_t max_bytes = 0;
  std::vector<std::string> candidate_lists;
  bool exhaustive = false;
  bool model_given = false;  // -m on the command line (not the default)
  bool selecting() const { return model == "auto" || max_rmse || min_ssim || max_bytes > 0; }
};

struct Row {
  std::string input, output;
  bool ok = false;
  std::string error;
  EncodeResult result;
  double read_seconds = 0;
  nlohmann::json selection;  // the auto-selection report, when selecting
  std::vector<std::string> selection_lines;  // the choice and the runners-up, for stderr
};

// "--candidates cube:fit=lsq,octa,mix:kernel=vmf,lobes=8": specs contain commas, so a piece
// with '=' and without ':' continues the spec before it ("lobes=8" belongs to mix).
std::vector<std::string> split_candidates(const std::vector<std::string>& lists) {
  std::vector<std::string> specs;
  for (const std::string& list : lists) {
    size_t start = 0;
    while (start <= list.size()) {
      const size_t comma = std::min(list.find(',', start), list.size());
      const std::string piece = list.substr(start, comma - start);
      const bool continues = piece.find('=') != std::string::npos && piece.find(':') == std::string::npos;
      if (continues && !specs.empty()) specs.back() += "," + piece;
      else if (!piece.empty()) specs.push_back(piece);
      start = comma + 1;
    }
  }
  return specs;
}

nlohmann::json metrics_json(const Metrics& m) { return {{"rmse", m.rmse}, {"rmse_sa", m.rmse_sa}, {"ssim", m.ssim}}; }

nlohmann::json selection_json(const eval::Selection& s) {
  nlohmann::json target = {{"max_bytes", s.target.max_bytes}};
  target["max_rmse"] = s.target.max_rmse ? nlohmann::json(*s.target.max_rmse) : nlohmann::json(nullptr);
  target["min_ssim"] = s.target.min_ssim ? nlohmann::json(*s.target.min_ssim) : nlohmann::json(nullptr);
  nlohmann::json j = {{"mode", s.mode}, {"target", target}, {"fits", s.fits}, {"screen_fits", s.screen_fits}};
  j["chosen"] = {{"candidate", s.chosen_candidate}, {"model", s.chosen.spec}, {"bytes", s.chosen.blob.size()}};
  j["chosen"].update(metrics_json(s.chosen.metrics));
  j["candidates"] = nlohmann::json::array();
  for (const eval::CandidateReport& r : s.ranking) {
    nlohmann::json c = {{"candidate", r.candidate}, {"outcome", eval::to_string(r.outcome)}, {"fits", r.fits}};
    if (!r.model.empty()) {
      c["model"] = r.model;
      c["bytes"] = r.bytes;
      c.update(metrics_json(r.metrics));
    }
    if (r.screen_fits > 0) c["screen_fits"] = r.screen_fits;
    if (r.screen_rmse) c["screen_rmse"] = *r.screen_rmse;
    if (!r.reason.empty()) c["reason"] = r.reason;
    j["candidates"].push_back(c);
  }
  return j;
}

std::vector<std::string> selection_lines(const eval::Selection& s) {
  std::vector<std::string> lines;
  char buf[256];
  std::snprintf(buf, sizeof buf, "  chose %s (%s) of %zu candidates, %d fits, %d screening fits on coarse copies",
                s.chosen_candidate.c_str(), s.mode.c_str(), s.ranking.size(), s.fits, s.screen_fits);
  lines.push_back(buf);
  for (size_t i = 0; i < s.ranking.size(); ++i) {
    const eval::CandidateReport& r = s.ranking[i];
    std::string line = "  " + std::string(i == 0 ? "winner   " : "runner-up") + " " + r.candidate + ": " + eval::to_string(r.outcome);
    if (!r.model.empty()) {
      std::snprintf(buf, sizeof buf, ", %s %zu B rmse %.4g ssim %.4f", r.model.c_str(), r.bytes, r.metrics.rmse, r.metrics.ssim);
      line += buf;
    }
    if (!r.reason.empty()) line += " (" + r.reason + ")";
    lines.push_back(line);
  }
  return lines;
}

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
  j["precision"] = r.model ? std::string(format::to_string(r.model->context().precision)) : o.precision;
  if (!row.selection.is_null()) j["selection"] = row.selection;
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
  if (o.selecting()) {
    eval::SelectionOptions select;
    select.target.max_rmse = o.max_rmse;
    select.target.min_ssim = o.min_ssim;
    select.target.max_bytes = o.max_bytes ? o.max_bytes : o.budget;
    // -m auto alone: the documented default target, relative to this input's level.
    if (!select.target.has_error_target() && select.target.max_bytes == 0) {
      select.target.max_rmse = eval::kDefaultRelativeRmse * eval::input_rms(image->image, encode.context.domain);
    }
    select.candidates = split_candidates(o.candidate_lists);
    if (select.candidates.empty() && o.model_given && o.model != "auto") select.candidates = {o.model};
    select.context = encode.context;
    select.fit = encode.fit;
    select.exhaustive = o.exhaustive;
    select.explain = [&input](const std::string& m) { spdlog::debug("{}: auto: {}", input, m); };
    auto selection = eval::select_model(image->image, select);
    if (!selection.ok()) {
      row.error = selection.status().WithContext(input).message();
      return row;
    }
    row.selection = selection_json(selection.value());
    row.selection_lines = selection_lines(selection.value());
    const Status written = write_file_atomic(output, selection->chosen.blob);
    if (!written.ok()) {
      row.error = written.message();
      return row;
    }
    row.result = std::move(selection->chosen);
    row.ok = true;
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
  if (!precision) { spdlog::error("--precision {}: expected f32, f16 or q", o.precision); return kExitUsage; }
  if (!read.ok()) { spdlog::error("{}", read.status().message()); return kExitUsage; }
  if (o.selecting() && o.max_bytes && o.budget && o.max_bytes != o.budget) {
    spdlog::error("-b {} and --max-bytes {}: give one ceiling", o.budget, o.max_bytes);
    return kExitUsage;
  }
  if (o.selecting() && o.no_metrics) { spdlog::error("--no-metrics: auto-selection measures every candidate"); return kExitUsage; }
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
  if (auto model = Registry::instance().create(o.model, probe); !o.selecting() && !model.ok()) {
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
      for (const std::string& line : row.selection_lines) spdlog::info("{}", line);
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
  sub->add_option("-m,--model", o->model, "model spec NAME[:key=value,...], see `sphc models`; auto: choose (see --max-rmse)")->capture_default_str();
  sub->add_option("-b,--budget", o->budget, "byte budget: the blob, header included, never exceeds it");
  sub->add_option("-o,--output", o->output, "output blob (one input)");
  sub->add_option("-O,--output-dir", o->output_dir, "output folder: <input stem>.sphc per input");
  sub->add_option("--domain", o->domain, "sphere|hemi (hemi: z >= 0)")->capture_default_str();
  sub->add_option("--precision", o->precision, "storage of parameters: f32, f16, or q (quantized and range coded, format version 2; families that have it)")->capture_default_str();
  sub->add_flag("--json", o->json, "one JSON object per input on stdout (JSON Lines)");
  sub->add_option("-j,--jobs", o->jobs, "inputs encoded in parallel")->capture_default_str()->check(CLI::Range(1, 256));
  sub->add_option("--threads", o->threads, "threads per fit (default: cores / jobs)")->check(CLI::Range(0, 256));
  sub->add_option("--seed", o->seed, "seed of randomized fitters")->capture_default_str();
  sub->add_flag("--no-metrics", o->no_metrics, "skip measuring rmse/ssim against the input");
  sub->add_option("--max-rmse", o->max_rmse, "auto-select the smallest blob whose rmse is at most X");
  sub->add_option("--min-ssim", o->min_ssim, "auto-select the smallest blob whose ssim is at least Y");
  sub->add_option("--max-bytes", o->max_bytes,
                  "ceiling of the auto-selection; alone (-m auto): the blob of lowest rmse within B bytes");
  sub->add_option("--candidates", o->candidate_lists,
                  "auto-selection candidates, a comma list of specs (default: every registered family)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_flag("--exhaustive", o->exhaustive,
                "auto-selection: fit every candidate in full, no screening on coarse copies (slower, for checking)");
  CLI::Option* model_option = sub->get_option("-m");
  o->image.add_to(*sub);
  return {sub, [o, model_option] {
            o->model_given = model_option->count() > 0;
            return run_encode(*o);
          }};
}

}  // namespace sphc::cli
