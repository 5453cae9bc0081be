// sphc eval: sweeps inputs x model specs x byte budgets, reports error, size and speed per row
// and the survey's geometric means (Sec. 6.1), plots them, and compares with a baseline.
//
// Exit codes: 0 all rows ok or skipped (a budget below a model's smallest configuration is an
// expected gap of a sweep, reported as "skipped") and no baseline regression; 1 a row failed
// (unreadable input, fit or measurement error; the sweep still completes every other row) or
// --baseline found a regression; 2 usage errors (bad flag, spec, budget list) before any work.
// A row stopped by --row-timeout is reported as "timeout" and is no failure: the cap is the
// user's choice, like a budget below a model's smallest size.
//
// --merge REPORT (repeatable) adds the rows of earlier reports to this sweep's before the summary,
// plots and JSON are made; with --merge, inputs, -m and -b are optional (a sweep whose models
// need different budget ranges is run in parts and merged, as scripts/reproduce_survey.sh does).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli/common.h"
#include "cli/input_options.h"
#include "eval/baseline.h"
#include "eval/report.h"
#include "eval/summary.h"
#include "eval/sweep.h"
#include "eval/sweep_plot.h"
#include "image/downsample.h"
#include "image/io.h"

namespace sphc::cli {
namespace {

struct EvalCommandOptions {
  std::vector<std::string> inputs;
  std::vector<std::string> models;
  std::vector<std::string> budget_lists;
  std::string domain = "sphere";
  std::string precision = "f32";
  std::string json, csv, plot, baseline;
  std::vector<std::string> merge;
  double tolerance = 0.02;
  int jobs = 1;
  int threads = 0;
  int restarts = 1;
  int lookup_directions = 4096;
  double row_timeout = 0;
  double time_budget = 0;
  size_t max_texels = 0;
  ImageInputOptions image;
};

Result<std::vector<size_t>> parse_budgets(const std::vector<std::string>& lists) {
  std::vector<size_t> budgets;
  for (const std::string& list : lists) {
    size_t start = 0;
    while (start <= list.size()) {
      const size_t comma = std::min(list.find(',', start), list.size());
      const std::string item = list.substr(start, comma - start);
      size_t used = 0;
      unsigned long long value = 0;
      try {
        value = std::stoull(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (item.empty() || used != item.size() || value == 0 || item[0] == '-') {
        return Status::Invalid("-b " + list + ": \"" + item + "\" is not a positive byte count");
      }
      budgets.push_back(static_cast<size_t>(value));
      start = comma + 1;
    }
  }
  return budgets;
}

Status write_text(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text;
    std::cout.flush();
    return Status::Ok();
  }
  return write_file_atomic(path, std::vector<uint8_t>(text.begin(), text.end()));
}

// The geometric-mean table a person reads on stdout when no machine output goes there.
void print_summary_table(const std::vector<eval::SummaryPoint>& summary) {
  std::printf("%-10s %-28s %8s %9s %6s %11s %8s %10s %10s\n", "dataset", "model", "budget", "bytes", "n", "rmse", "ssim",
              "encode_s", "lookup_ns");
  for (const eval::SummaryPoint& p : summary) {
    std::printf("%-10s %-28s %8zu %9.0f %6zu %11.5g %8.4f %10.4g %10.4g\n", p.dataset.c_str(), p.spec.c_str(), p.budget,
                p.bytes, p.inputs, p.rmse, p.ssim, p.encode_s, p.lookup_ns);
  }
  std::fflush(stdout);
}

int run_eval(const EvalCommandOptions& o) {
  const auto domain = domain_from_string(o.domain);
  const auto precision = format::precision_from_string(o.precision);
  auto read = o.image.read_options();
  auto budgets = parse_budgets(o.budget_lists);
  if (!domain) { spdlog::error("--domain {}: expected sphere or hemi", o.domain); return kExitUsage; }
  if (!precision) { spdlog::error("--precision {}: expected f32, f16 or q", o.precision); return kExitUsage; }
  if (!read.ok()) { spdlog::error("{}", read.status().message()); return kExitUsage; }
  if (!budgets.ok()) { spdlog::error("{}", budgets.status().message()); return kExitUsage; }
  if (o.tolerance < 0) { spdlog::error("--tolerance {}: must be >= 0", o.tolerance); return kExitUsage; }

  // Rows of earlier reports to merge: read first, like the baseline.
  auto read_report = [](const std::string& path) -> Result<std::vector<eval::SweepRow>> {
    auto bytes = read_file(path);
    if (!bytes.ok()) return bytes.status();
    const auto parsed = nlohmann::json::parse(bytes->begin(), bytes->end(), nullptr, false);
    if (parsed.is_discarded()) return Status::Invalid(path + ": not valid JSON");
    auto rows = eval::rows_from_json(parsed);
    if (!rows.ok()) return rows.status().WithContext(path);
    return rows;
  };
  std::vector<eval::SweepRow> merged;
  for (const std::string& path : o.merge) {
    auto rows = read_report(path);
    if (!rows.ok()) { spdlog::error("--merge: {}", rows.status().message()); return kExitUsage; }
    merged.insert(merged.end(), rows->begin(), rows->end());
  }
  const bool sweeping = !o.inputs.empty();
  if (!sweeping && o.merge.empty()) { spdlog::error("give INPUT files (or --merge REPORT)"); return kExitUsage; }

  eval::SweepOptions options;
  options.specs = o.models;
  options.budgets = budgets.value();
  options.domain = *domain;
  options.precision = *precision;
  options.restarts = o.restarts;
  options.jobs = o.jobs;
  options.threads = o.threads;
  options.lookup_directions = o.lookup_directions;
  options.row_timeout_s = o.row_timeout;
  options.time_budget_s = o.time_budget;
  if (const Status valid = eval::validate(options); sweeping && !valid.ok()) {
    spdlog::error("{}", valid.message());
    return kExitUsage;
  }
  // The baseline is read before the sweep: a missing or malformed one is a usage error, found
  // before minutes of work.
  std::vector<eval::SweepRow> baseline_rows;
  if (!o.baseline.empty()) {
    auto rows = read_report(o.baseline);
    if (!rows.ok()) { spdlog::error("--baseline: {}", rows.status().message()); return kExitUsage; }
    baseline_rows = std::move(rows.value());
  }

  const auto start = std::chrono::steady_clock::now();
  // Each input is read once and shared by all its rows.
  std::vector<eval::SweepInput> inputs;
  for (const std::string& path : o.inputs) {
    eval::SweepInput input;
    input.name = path;
    input.dataset = eval::dataset_of(path);
    auto image = read_spherical_image(path, read.value());
    if (image.ok()) {
      const size_t read_texels = image->image.pixel_count();
      SphericalImage pixels = std::move(image->image);
      // --max-texels: 2x2 box means (image/downsample.h) until the input fits.
      while (o.max_texels > 0 && pixels.pixel_count() > o.max_texels) {
        auto half = halve_resolution(pixels);
        if (!half) break;
        pixels = std::move(*half);
      }
      if (o.max_texels > 0 && pixels.pixel_count() != read_texels) {
        spdlog::debug("{}: halved to {}x{}{} for --max-texels {}", path, pixels.width(), pixels.height(),
                      pixels.geometry() == ImageGeometry::kCube ? "x6" : "", o.max_texels);
      }
      input.image = std::make_shared<const SphericalImage>(std::move(pixels));
    } else {
      input.read_error = image.status().message();
    }
    inputs.push_back(std::move(input));
  }

  const size_t total = inputs.size() * options.specs.size() * options.budgets.size();
  Progress progress("evaluating", total, true);
  auto rows = eval::run_sweep(inputs, options, [&](size_t, const eval::SweepRow& row) {
    progress.clear();
    if (row.status == eval::RowStatus::kFailed) {
      spdlog::error("{} {} -b {}: {}", row.input, row.spec, row.budget, row.error);
    } else if (row.status == eval::RowStatus::kTimedOut) {
      spdlog::warn("{} {} -b {}: {}", row.input, row.spec, row.budget, row.error);
    } else if (row.status == eval::RowStatus::kSkipped) {
      spdlog::debug("{} {} -b {}: skipped: {}", row.input, row.spec, row.budget, row.error);
    } else {
      spdlog::debug("{} {} -b {}: {} B {} rmse {:.5g} ssim {:.4f} encode {} lookup {:.0f} ns", row.input, row.spec,
                    row.budget, row.bytes, row.model, row.rmse, row.ssim, human_seconds(row.encode_s), row.lookup_ns);
    }
    progress.advance();
  });
  progress.finish();
  rows.insert(rows.end(), merged.begin(), merged.end());
  // Specs and budgets of the summary: this sweep's, then those only the merged rows have.
  for (const eval::SweepRow& r : merged) {
    if (std::find(options.specs.begin(), options.specs.end(), r.spec) == options.specs.end()) options.specs.push_back(r.spec);
    if (std::find(options.budgets.begin(), options.budgets.end(), r.budget) == options.budgets.end()) {
      options.budgets.push_back(r.budget);
    }
  }
  std::sort(options.budgets.begin(), options.budgets.end());
  const auto summary = eval::summarize(rows, options.specs, options.budgets);

  int code = kExitOk;
  auto write_or_fail = [&](const std::string& path, const std::string& text, const char* what) {
    if (path.empty()) return;
    if (const Status s = write_text(path, text); !s.ok()) {
      spdlog::error("{} {}: {}", what, path, s.message());
      code = kExitFailed;
    }
  };
  write_or_fail(o.json, eval::sweep_to_json(rows, summary, options).dump(2) + "\n", "--json");
  write_or_fail(o.csv, eval::rows_to_csv(rows), "--csv");
  if (!o.plot.empty()) {
    std::vector<std::string> names;
    for (const auto& r : rows) {
      if (std::find(names.begin(), names.end(), r.input) == names.end()) names.push_back(r.input);
    }
    const std::string title = "sphc eval: " + std::to_string(names.size()) + " input" + (names.size() > 1 ? "s" : "") +
                              ", " + std::string(to_string(options.domain)) + ", " + o.precision;
    write_or_fail(o.plot, eval::render_svg(eval::sweep_figure(summary, options.specs, title)), "--plot");
  }
  const bool stdout_taken = o.json == "-" || o.csv == "-" || o.plot == "-";
  if (!stdout_taken && o.json.empty() && o.csv.empty() && o.plot.empty()) print_summary_table(summary);

  size_t ok = 0, skipped = 0, failed = 0, timed_out = 0;
  for (const auto& r : rows) {
    if (r.status == eval::RowStatus::kOk) ++ok;
    else if (r.status == eval::RowStatus::kSkipped) ++skipped;
    else if (r.status == eval::RowStatus::kTimedOut) ++timed_out;
    else ++failed;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("evaluated {} rows: {} ok, {} skipped (budget below the model's smallest size), {} failed{}, in {}",
               rows.size(), ok, skipped, failed,
               timed_out ? ", " + std::to_string(timed_out) + " timed out" : std::string(),
               human_seconds(seconds));
  if (failed) code = kExitFailed;

  if (!o.baseline.empty()) {
    const auto comparison = eval::compare_with_baseline(rows, baseline_rows, o.tolerance);
    // Differences are the command's data: stdout, unless stdout carries a JSON or CSV stream.
    FILE* out = stdout_taken ? stderr : stdout;
    size_t regressions = 0;
    for (const auto& d : comparison.differences) {
      if (eval::is_regression(d.kind)) ++regressions;
      std::fprintf(out, "%s %s -b %zu: %s: %s\n", d.input.c_str(), d.spec.c_str(), d.budget, eval::to_string(d.kind),
                   d.detail.c_str());
    }
    std::fflush(out);
    if (comparison.regressed()) {
      spdlog::error("baseline {}: {} of {} matched rows regressed beyond the tolerance of {:g} (relative)", o.baseline,
                    regressions, comparison.matched, o.tolerance);
      code = kExitFailed;
    } else {
      spdlog::info("baseline {}: {} rows matched, none worse than the tolerance of {:g} (relative)", o.baseline,
                   comparison.matched, o.tolerance);
    }
  }
  return code;
}

}  // namespace

Command add_eval_command(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<EvalCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "eval", "sweep inputs x models x budgets: error, size, speed, geometric means, plots, baseline comparison");
  sub->add_option("inputs", o->inputs, "image files, or folders of six cube faces (data set = parent folder)");
  sub->add_option("-m,--model", o->models, "model spec, once per model (specs contain commas), see `sphc models`")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("-b,--budgets", o->budget_lists, "byte budgets, a comma list (e.g. 256,1024,4096); may repeat")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("--domain", o->domain, "sphere|hemi (hemi: z >= 0)")->capture_default_str();
  sub->add_option("--precision", o->precision, "storage of parameters: f32, f16, or q (quantized and range coded, format version 2; families that have it)")->capture_default_str();
  sub->add_option("--merge", o->merge, "add the rows of an earlier --json report (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("--json", o->json, "write {rows, summary, options} to FILE (- for stdout)");
  sub->add_option("--csv", o->csv, "write the rows as CSV to FILE (- for stdout)");
  sub->add_option("--plot", o->plot, "write SVG charts (error over size, encode time, lookup time) to FILE");
  sub->add_option("--baseline", o->baseline, "compare with an earlier --json report; exit 1 on a regression");
  sub->add_option("--tolerance", o->tolerance, "relative worsening of rmse or ssim allowed by --baseline")
      ->capture_default_str();
  sub->add_option("-j,--jobs", o->jobs, "rows evaluated in parallel")->capture_default_str()->check(CLI::Range(1, 256));
  sub->add_option("--threads", o->threads, "threads per row (default: cores / jobs)")->check(CLI::Range(0, 256));
  sub->add_option("--restarts", o->restarts, "encodes per row with seeds 0..N-1: rmse min, quartiles, max")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  sub->add_option("--lookup-directions", o->lookup_directions, "random directions timed for lookup_ns")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 24));
  sub->add_option("--row-timeout", o->row_timeout,
                  "stop a row after S seconds of wall time and report it as timed out (each row then runs in a child "
                  "process; 0: no cap)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--time-budget", o->time_budget,
                  "wall-time budget of the whole sweep in seconds: rows not started by then are reported as timed out, "
                  "running ones are stopped at it (0: none)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--max-texels", o->max_texels,
                  "halve each input (2x2 box means) until it has at most N texels (0: as read); rows measure against "
                  "the halved input")
      ->capture_default_str();
  o->image.add_to(*sub);
  return {sub, [o] { return run_eval(*o); }};
}

}  // namespace sphc::cli
