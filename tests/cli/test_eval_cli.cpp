// End-to-end tests of `sphc eval` and of `sphc encode`'s auto-selection: row counts and keys,
// geometric means, a parseable SVG, exit codes of failures and baselines, and an auto-selected
// blob whose independently measured RMSE meets the target.
#include <OpenImageIO/imageio.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

#include "cli/cli_runner.h"
#include "eval/svg_check.h"

using namespace sphc::test;

namespace {

// A smooth HDR-like equirect with a bright spot, written with OpenImageIO directly.
void write_sky(const std::string& path, int width, double spot_gain) {
  const int height = width / 2;
  std::vector<float> pixels(static_cast<size_t>(width) * height * 3);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const double theta = M_PI * (j + 0.5) / height, phi = 2 * M_PI * (0.5 - (i + 0.5) / width);
      const double x = std::sin(theta) * std::cos(phi), y = std::sin(theta) * std::sin(phi), z = std::cos(theta);
      const double spot = std::exp(30.0 * (0.6 * x + 0.8 * z - 1.0));
      float* p = &pixels[(static_cast<size_t>(j) * width + i) * 3];
      p[0] = static_cast<float>(0.5 + 0.3 * z + spot_gain * spot);
      p[1] = static_cast<float>(0.4 + 0.2 * x + 0.7 * spot_gain * spot);
      p[2] = static_cast<float>(0.3 + 0.1 * y + 0.3 * spot_gain * spot);
    }
  }
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  auto out = OIIO::ImageOutput::create(path);
  REQUIRE(out);
  REQUIRE(out->open(path, OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT)));
  REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
  out->close();
}

std::vector<float> read_pixels(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  REQUIRE(in);
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> pixels(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
  return pixels;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

// Two families besides the cube that are registered now, cheap grids first; when fewer exist,
// variants of the cube (the test adapts to what colleagues have registered).
std::vector<std::string> three_models() {
  const auto r = run_sphc("models --json");
  REQUIRE(r.code == 0);
  std::set<std::string> sphere_families;
  for (const auto& f : nlohmann::json::parse(r.out)) {
    for (const auto& d : f["domains"]) {
      if (d == "sphere") sphere_families.insert(f["name"].get<std::string>());
    }
  }
  std::vector<std::string> models = {"cube"};
  for (const char* preferred : {"octa", "healpix", "polar", "icosa", "isocube", "sh"}) {
    if (models.size() < 3 && sphere_families.count(preferred)) models.push_back(preferred);
  }
  for (const char* variant : {"cube:fit=lsq", "cube:fit=area"}) {
    if (models.size() < 3) models.push_back(variant);
  }
  return models;
}

std::string model_flags(const std::vector<std::string>& models) {
  std::string flags;
  for (const auto& m : models) flags += " -m " + m;
  return flags;
}

// The sweep's contract on a report of `inputs` x `models` x 3 budgets.
void check_report(const nlohmann::json& report, size_t inputs, const std::vector<std::string>& models) {
  REQUIRE(report["rows"].size() == inputs * models.size() * 3);
  for (const auto& row : report["rows"]) {
    INFO(row.dump());
    for (const char* key : {"input", "model", "budget", "bytes", "payload_bytes", "rmse", "rmse_sa", "ssim", "encode_s",
                            "decode_s", "lookup_ns"}) {
      INFO(key);
      REQUIRE(row.contains(key));
    }
    REQUIRE(row["status"] == "ok");
    CHECK(row["bytes"].get<size_t>() <= row["budget"].get<size_t>());
    CHECK(row["rmse"].get<double>() >= 0);
    CHECK(row["lookup_ns"].get<double>() > 0);
  }
  // Geometric means per model and budget over the inputs ("all"), here recomputed by hand.
  size_t checked = 0;
  for (const auto& point : report["summary"]) {
    if (point["dataset"] != "all") continue;
    double log_sum = 0;
    int n = 0;
    for (const auto& row : report["rows"]) {
      if (row["spec"] == point["model"] && row["budget"] == point["budget"]) {
        log_sum += std::log(row["rmse"].get<double>());
        ++n;
      }
    }
    CHECK(n == static_cast<int>(inputs));
    CHECK(point["rmse"].get<double>() == Approx(std::exp(log_sum / n)).epsilon(1e-9));
    ++checked;
  }
  CHECK(checked == models.size() * 3);
}

void check_plot(const std::string& path, const std::vector<std::string>& models) {
  const auto svg = parse_svg(slurp(path));
  INFO(svg.parse_error);
  REQUIRE(svg.parsed);
  CHECK(svg.charts >= 4);
  CHECK(svg.charts % 4 == 0);
  CHECK(svg.curves == svg.charts * static_cast<int>(models.size()));
  CHECK(svg.pareto_fronts == svg.charts / 2);
  CHECK(svg.axis_labels == 2 * svg.charts);
  for (const auto& m : models) CHECK(svg.text.find(m) != std::string::npos);
  CHECK(svg.text.find("blob size [bytes]") != std::string::npos);
}

}  // namespace

TEST_CASE("eval on synthetic maps: 27 rows with every key, geometric means, an SVG plot, CSV", "[eval][cli]") {
  TempDir dir;
  const std::vector<std::string> inputs = {dir / "skies/a.exr", dir / "skies/b.exr", dir / "other/c.exr"};
  write_sky(inputs[0], 64, 4);
  write_sky(inputs[1], 48, 8);
  write_sky(inputs[2], 64, 1);
  const std::vector<std::string> models = {"cube", "cube:fit=lsq", "cube:size=1,fit=lsq"};
  const auto r = run_sphc("eval " + inputs[0] + " " + inputs[1] + " " + inputs[2] + model_flags(models) +
                          " -b 256,1024,4096 --jobs 2 --lookup-directions 512 --json " + (dir / "out.json") +
                          " --csv " + (dir / "out.csv") + " --plot " + (dir / "out.svg"));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.find("27 rows: 27 ok") != std::string::npos);
  const auto report = read_json(dir / "out.json");
  check_report(report, 3, models);
  // Inputs from two folders: geometric means per data set too.
  std::set<std::string> datasets;
  for (const auto& p : report["summary"]) datasets.insert(p["dataset"].get<std::string>());
  CHECK(datasets == std::set<std::string>{"all", "skies", "other"});
  check_plot(dir / "out.svg", models);
  const std::string csv = slurp(dir / "out.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 28);
  // Determinism: rows in input x model x budget order with resolved specs.
  CHECK(report["rows"][0]["input"] == inputs[0]);
  CHECK(report["rows"][3]["spec"] == "cube:fit=lsq");
  CHECK(report["rows"][8]["model"] == "cube:size=1,fit=lsq");
  CHECK(report["rows"][26]["input"] == inputs[2]);
}

TEST_CASE("eval on three real maps with three registered models gives 27 rows", "[eval][cli]") {
  const std::vector<std::string> inputs = {shared_data("ndf/bunny00"), shared_data("ndf/camel"), shared_data("ndf/cow")};
  for (const auto& in : inputs) {
    if (!exists(in)) {
      WARN("skipped: ../shared/data not found");
      return;
    }
  }
  TempDir dir;
  const auto models = three_models();
  const auto r = run_sphc("eval " + inputs[0] + " " + inputs[1] + " " + inputs[2] + model_flags(models) +
                          " -b 256,1024,4096 --jobs 2 --lookup-directions 512 --json " + (dir / "real.json") +
                          " --plot " + (dir / "real.svg"));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto report = read_json(dir / "real.json");
  check_report(report, 3, models);
  check_plot(dir / "real.svg", models);
  // Error falls with size for every model's geometric mean.
  for (const auto& m : models) {
    std::vector<double> rmse;
    for (const auto& p : report["summary"]) {
      if (p["model"] == m) rmse.push_back(p["rmse"].get<double>());
    }
    REQUIRE(rmse.size() == 3);
    CHECK(rmse[2] < rmse[0]);
  }
}

TEST_CASE("eval: a failed row is reported, the sweep goes on, exit 1, skipped rows are no failure", "[eval][cli]") {
  TempDir dir;
  write_sky(dir / "a.exr", 32, 2);
  auto r = run_sphc("eval " + (dir / "a.exr") + " " + (dir / "missing.exr") + " -m cube -b 40,512 --json " +
                    (dir / "out.json"));
  INFO(r.err);
  CHECK(r.code == 1);
  CHECK(r.err.find("missing.exr") != std::string::npos);
  const auto report = read_json(dir / "out.json");
  REQUIRE(report["rows"].size() == 4);
  CHECK(report["rows"][0]["status"] == "skipped");  // 40 bytes hold no cube
  CHECK(report["rows"][1]["status"] == "ok");
  CHECK(report["rows"][2]["status"] == "failed");
  // Only skipped rows: exit 0.
  r = run_sphc("eval " + (dir / "a.exr") + " -m cube -b 40,512");
  CHECK(r.code == 0);
  CHECK(r.out.find("cube") != std::string::npos);  // the table on stdout
  // Usage errors: exit 2 before any work.
  CHECK(run_sphc("eval " + (dir / "a.exr") + " -m nope -b 512").code == 2);
  CHECK(run_sphc("eval " + (dir / "a.exr") + " -m cube -b 512,x").code == 2);
  CHECK(run_sphc("eval " + (dir / "a.exr") + " -m cube -b 512 --baseline " + (dir / "none.json")).code == 2);
}

TEST_CASE("eval --restarts reports rmse quartiles per row", "[eval][cli]") {
  TempDir dir;
  write_sky(dir / "a.exr", 32, 2);
  const auto r = run_sphc("eval " + (dir / "a.exr") + " -m cube -b 512 --restarts 3 --json -");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto row = nlohmann::json::parse(r.out)["rows"][0];
  for (const char* key : {"rmse_min", "rmse_q1", "rmse_median", "rmse_q3", "rmse_max"}) {
    INFO(key);
    REQUIRE(row.contains(key));
    CHECK(row[key].get<double>() == row["rmse"].get<double>());  // the cube is deterministic
  }
  CHECK(row["restarts"] == 3);
}

TEST_CASE("eval --baseline: its own output passes, a baseline with halved errors fails", "[eval][cli]") {
  TempDir dir;
  write_sky(dir / "a.exr", 48, 3);
  const std::string sweep = "eval " + (dir / "a.exr") + " -m cube -m cube:fit=lsq -b 300,1200 --lookup-directions 64";
  auto r = run_sphc(sweep + " --json " + (dir / "base.json"));
  REQUIRE(r.code == 0);
  r = run_sphc(sweep + " --baseline " + (dir / "base.json"));
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(r.err.find("4 rows matched") != std::string::npos);

  auto halved = read_json(dir / "base.json");
  for (auto& row : halved["rows"]) row["rmse"] = row["rmse"].get<double>() / 2;
  std::ofstream(dir / "halved.json") << halved.dump();
  r = run_sphc(sweep + " --baseline " + (dir / "halved.json") + " --tolerance 0.02");
  CHECK(r.code == 1);
  CHECK(r.out.find("worse") != std::string::npos);  // the differing rows, printed
  CHECK(r.out.find("cube:fit=lsq -b 1200") != std::string::npos);
  // A tolerance wide enough accepts it.
  CHECK(run_sphc(sweep + " --baseline " + (dir / "halved.json") + " --tolerance 1.5").code == 0);

  // --merge: rows of two reports, one summary and plot over both (no inputs needed).
  r = run_sphc("eval " + (dir / "a.exr") + " -m cube:size=2 -b 500 --json " + (dir / "more.json"));
  REQUIRE(r.code == 0);
  r = run_sphc("eval --merge " + (dir / "base.json") + " --merge " + (dir / "more.json") + " --json " +
               (dir / "merged.json") + " --plot " + (dir / "merged.svg"));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto merged = read_json(dir / "merged.json");
  CHECK(merged["rows"].size() == 5);
  CHECK(merged["summary"].size() == 3 * 3);  // three specs x budgets {300, 500, 1200}
  check_plot(dir / "merged.svg", {"cube", "cube:fit=lsq", "cube:size=2"});
  CHECK(run_sphc("eval --json " + (dir / "x.json")).code == 2);  // neither inputs nor --merge
}

TEST_CASE("encode --max-rmse: a blob meeting the target, no larger than the sweep's best row", "[eval][cli]") {
  TempDir dir;
  const std::string input = dir / "sky.exr";
  write_sky(input, 64, 4);
  const std::vector<std::string> candidates = {"cube", "cube:fit=lsq"};
  auto r = run_sphc("eval " + input + model_flags(candidates) + " -b 400,1000,2500,5000 --json " + (dir / "sweep.json"));
  REQUIRE(r.code == 0);
  const auto sweep = read_json(dir / "sweep.json");
  const double target = sweep["rows"][2]["rmse"].get<double>();  // area cube at 2500 bytes
  size_t best_bytes = SIZE_MAX;
  for (const auto& row : sweep["rows"]) {
    if (row["rmse"].get<double>() <= target) best_bytes = std::min(best_bytes, row["bytes"].get<size_t>());
  }
  char target_text[64];
  std::snprintf(target_text, sizeof target_text, "%.17g", target);
  r = run_sphc("encode " + input + " --max-rmse " + target_text + " --max-bytes 6000 --candidates cube,cube:fit=lsq -o " +
               (dir / "auto.sphc") + " --json -v");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.contains("selection"));
  CHECK(j["selection"]["mode"] == "smallest meeting target");
  CHECK(j["selection"]["candidates"].size() == 2);
  const size_t bytes = std::filesystem::file_size(dir / "auto.sphc");
  CHECK(bytes == j["bytes"].get<size_t>());
  CHECK(bytes <= best_bytes);
  CHECK(r.err.find("runner-up") != std::string::npos);
  CHECK(r.err.find("auto:") != std::string::npos);  // -v explains the search
  // Independently measured: decode into the input's layout, RMSE over all pixels here.
  REQUIRE(run_sphc("decode " + (dir / "auto.sphc") + " --like " + input + " -o " + (dir / "back.exr")).code == 0);
  const auto a = read_pixels(input), b = read_pixels(dir / "back.exr");
  REQUIRE(a.size() == b.size());
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  CHECK(std::sqrt(sum / static_cast<double>(a.size())) <= target * (1 + 1e-5));
  // The same with sphc metrics as the judge.
  CHECK(run_sphc("metrics " + input + " " + (dir / "back.exr") + " --max-rmse " + std::to_string(target * (1 + 1e-5))).code == 0);
}

TEST_CASE("encode auto-selection: unreachable targets exit 1, -m auto --max-bytes gives the lowest error", "[eval][cli]") {
  TempDir dir;
  const std::string input = dir / "sky.exr";
  write_sky(input, 32, 2);
  auto r = run_sphc("encode " + input + " --max-rmse 1e-9 --max-bytes 500 --candidates cube,cube:fit=lsq -o " +
                    (dir / "x.sphc"));
  CHECK(r.code == 1);
  CHECK(r.err.find("no candidate model meets") != std::string::npos);
  CHECK_FALSE(exists(dir / "x.sphc"));
  r = run_sphc("encode " + input + " -m auto --max-bytes 700 --candidates cube,cube:fit=lsq -o " + (dir / "y.sphc") +
               " --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["selection"]["mode"] == "lowest rmse within max bytes");
  CHECK(std::filesystem::file_size(dir / "y.sphc") <= 700);
  for (const auto& c : j["selection"]["candidates"]) CHECK(j["rmse"].get<double>() <= c["rmse"].get<double>());
  // A single explicit -m with a target searches that model's sizes only.
  r = run_sphc("encode " + input + " -m cube:fit=lsq --min-ssim 0.5 -o " + (dir / "z.sphc") + " --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto z = nlohmann::json::parse(r.out);
  CHECK(z["selection"]["candidates"].size() == 1);
  CHECK(z["ssim"].get<double>() >= 0.5);
  CHECK(run_sphc("encode " + input + " -m auto -b 500 --max-bytes 700").code == 2);
}

TEST_CASE("encode -m auto --max-bytes: screened and --exhaustive give the same blob, -v says why each skip", "[eval][cli]") {
  TempDir dir;
  const std::string input = std::string(SPHC_SOURCE_DIR) + "/samples/equirect-pmndrs-apartment/apartment.exr";
  const std::string common = "encode " + input + " -m auto --max-bytes 1024 --candidates cube,healpix:fit=lsq,sh,sh@q --json";
  auto screened = run_sphc(common + " -v -o " + (dir / "s.sphc"));
  INFO(screened.err);
  REQUIRE(screened.code == 0);
  auto exhaustive = run_sphc(common + " --exhaustive -o " + (dir / "e.sphc"));
  REQUIRE(exhaustive.code == 0);
  const auto s = nlohmann::json::parse(screened.out), e = nlohmann::json::parse(exhaustive.out);
  CHECK(s["selection"]["chosen"]["candidate"] == e["selection"]["chosen"]["candidate"]);
  CHECK(slurp(dir / "s.sphc") == slurp(dir / "e.sphc"));
  CHECK(e["selection"]["screen_fits"] == 0);
  CHECK(s["selection"]["screen_fits"].get<int>() == 4);
  CHECK(s["selection"]["fits"].get<int>() < e["selection"]["fits"].get<int>());
  int skipped = 0;
  for (const auto& c : s["selection"]["candidates"]) {
    if (c["outcome"] != "cannot win") continue;
    ++skipped;
    CHECK(c.contains("screen_rmse"));
    CHECK(screened.err.find(c["candidate"].get<std::string>() + ": skipped, screened rmse") != std::string::npos);
  }
  CHECK(skipped >= 2);
}
