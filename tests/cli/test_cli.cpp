// End-to-end tests of the sphc binary: exit codes, outputs, JSON keys, determinism, bad input.
#include <OpenImageIO/imageio.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli/cli_runner.h"
#include "format/blob.h"

using namespace sphc::test;

namespace {

// A smooth HDR-like equirect with a bright spot, written with OpenImageIO directly.
void write_synthetic_equirect(const std::string& path, int width, int height) {
  std::vector<float> pixels(static_cast<size_t>(width) * height * 3);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const double theta = M_PI * (j + 0.5) / height, phi = 2 * M_PI * (0.5 - (i + 0.5) / width);
      const double x = std::sin(theta) * std::cos(phi), y = std::sin(theta) * std::sin(phi), z = std::cos(theta);
      const double spot = std::exp(40.0 * (0.6 * x + 0.8 * z - 1.0));
      float* p = &pixels[(static_cast<size_t>(j) * width + i) * 3];
      p[0] = static_cast<float>(0.5 + 0.3 * z + 8.0 * spot);
      p[1] = static_cast<float>(0.4 + 0.2 * x + 6.0 * spot);
      p[2] = static_cast<float>(0.3 + 0.1 * y + 2.0 * spot);
    }
  }
  auto out = OIIO::ImageOutput::create(path);
  REQUIRE(out);
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::FLOAT);
  REQUIRE(out->open(path, spec));
  REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
  out->close();
}

std::vector<float> read_pixels(const std::string& path, int* channels = nullptr) {
  auto in = OIIO::ImageInput::open(path);
  REQUIRE(in);
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> pixels(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
  if (channels) *channels = spec.nchannels;
  return pixels;
}

double independent_rmse(const std::vector<float>& a, const std::vector<float>& b) {
  REQUIRE(a.size() == b.size());
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(sum / static_cast<double>(a.size()));
}

}  // namespace

TEST_CASE("sphc --version names the blob format version encode writes", "[cli]") {
  const RunResult r = run_sphc("--version");
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("blob format version " + std::to_string(sphc::format::kFormatVersion)));
}

TEST_CASE("encode writes a blob within the budget and a summary line", "[cli]") {
  TempDir dir;
  const std::string input = dir / "sky.exr";
  write_synthetic_equirect(input, 128, 64);
  for (size_t budget : {1024, 4096, 16384}) {
    const auto r = run_sphc("encode " + input + " -m cube -b " + std::to_string(budget) + " -o " + (dir / "sky.sphc"));
    INFO(r.err);
    REQUIRE(r.code == 0);
    const auto size = std::filesystem::file_size(dir / "sky.sphc");
    CHECK(size <= budget);
    CHECK(size > budget / 2);  // the largest face size that fits, not a tiny one
    CHECK(r.err.find("sky.exr") != std::string::npos);
    CHECK(r.err.find("rmse") != std::string::npos);
  }
}

TEST_CASE("encode --json prints one JSON object per input with every key", "[cli]") {
  TempDir dir;
  write_synthetic_equirect(dir / "a.exr", 64, 32);
  write_synthetic_equirect(dir / "b.exr", 96, 48);
  const auto r = run_sphc("encode " + (dir / "a.exr") + " " + (dir / "b.exr") + " -m cube -b 2048 -O " +
                          (dir / "out") + " --json --jobs 2");
  INFO(r.err);
  REQUIRE(r.code == 0);
  std::istringstream lines(r.out);
  std::string line;
  int count = 0;
  for (; std::getline(lines, line); ++count) {
    const auto j = nlohmann::json::parse(line);
    for (const char* key : {"input", "output", "model", "bytes", "payload_bytes", "rmse", "rmse_sa", "ssim", "encode_s"}) {
      CHECK(j.contains(key));
    }
    CHECK(j["bytes"].get<size_t>() <= 2048);
    CHECK(j["payload_bytes"].get<size_t>() < j["bytes"].get<size_t>());
    CHECK(exists(j["output"].get<std::string>()));
  }
  CHECK(count == 2);
  CHECK(r.out.find("a.exr") < r.out.find("b.exr"));  // input order, whatever finished first
}

TEST_CASE("a batch goes on past a failed input and exits 1", "[cli]") {
  TempDir dir;
  write_synthetic_equirect(dir / "good.exr", 64, 32);
  const auto r = run_sphc("encode " + (dir / "missing.exr") + " " + (dir / "good.exr") + " -m cube -b 1024 -O " +
                          (dir / "out") + " --json");
  CHECK(r.code == 1);
  CHECK(exists(dir / "out/good.sphc"));
  CHECK(!exists(dir / "out/missing.sphc"));
  CHECK(r.err.find("missing.exr") != std::string::npos);
  CHECK(r.err.find("1 failed") != std::string::npos);
}

TEST_CASE("encoding the same input twice gives identical bytes with 1 or 2 jobs", "[cli]") {
  TempDir dir;
  write_synthetic_equirect(dir / "a.exr", 64, 32);
  write_synthetic_equirect(dir / "b.exr", 80, 40);
  for (const char* spec : {"cube", "cube:fit=lsq"}) {
    REQUIRE(run_sphc("encode " + (dir / "a.exr") + " " + (dir / "b.exr") + " -m " + spec + " -b 1500 -O " + (dir / "j1") +
                     " --jobs 1 --threads 1")
                .code == 0);
    REQUIRE(run_sphc("encode " + (dir / "a.exr") + " " + (dir / "b.exr") + " -m " + spec + " -b 1500 -O " + (dir / "j2") +
                     " --jobs 2")
                .code == 0);
    CHECK(slurp(dir / "j1/a.sphc") == slurp(dir / "j2/a.sphc"));
    CHECK(slurp(dir / "j1/b.sphc") == slurp(dir / "j2/b.sphc"));
  }
}

TEST_CASE("decode --like gives the input's layout and the reported rmse", "[cli]") {
  TempDir dir;
  std::vector<std::string> inputs = {dir / "syn.exr"};
  write_synthetic_equirect(inputs[0], 128, 64);
  for (const char* real : {"hdr/pmndrs-city.exr", "hdr/blender-studio.exr"}) {
    if (exists(shared_data(real))) inputs.push_back(shared_data(real));
  }
  for (const auto& input : inputs) {
    const auto enc = run_sphc("encode " + input + " -m cube -b 4096 -o " + (dir / "x.sphc") + " --json");
    INFO(input << "\n" << enc.err);
    REQUIRE(enc.code == 0);
    const double reported = nlohmann::json::parse(enc.out)["rmse"].get<double>();
    const auto dec = run_sphc("decode " + (dir / "x.sphc") + " --like " + input + " -o " + (dir / "back.exr"));
    INFO(dec.err);
    REQUIRE(dec.code == 0);
    const double measured = independent_rmse(read_pixels(input), read_pixels(dir / "back.exr"));
    CHECK(measured == Approx(reported).epsilon(0.01));
  }
}

TEST_CASE("decode --like on six-face folders gives the reported rmse (HDR, NDF, LDR)", "[cli]") {
  TempDir dir;
  for (const char* real : {"hdr/open3d-park", "ndf/bunny00", "ldr/redeclipse-jojo-city"}) {
    const std::string input = shared_data(real);
    if (!exists(input)) {
      WARN("skipped: ../shared/data not found");
      return;
    }
    const auto enc = run_sphc("encode " + input + " -m cube -b 4096 -o " + (dir / "x.sphc") + " --json");
    INFO(input << "\n" << enc.err);
    REQUIRE(enc.code == 0);
    const auto row = nlohmann::json::parse(enc.out);
    const double reported = row["rmse"].get<double>();
    const std::string back = dir / (std::string("back-") + std::filesystem::path(input).filename().string());
    const auto dec = run_sphc("decode " + (dir / "x.sphc") + " --like " + input + " -o " + back);
    INFO(dec.err);
    REQUIRE(dec.code == 0);
    // S is every texel of the six files: compare the files pairwise, texel by texel. A gray
    // input face was promoted to colour, so it is compared against each decoded channel.
    double sum = 0;
    size_t count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(input)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".exr" && ext != ".png" && ext != ".jpg") continue;
      const std::string decoded = (std::filesystem::path(back) / entry.path().filename()).string();
      REQUIRE(exists(decoded));
      int ca = 0, cb = 0;
      const auto a = read_pixels(entry.path().string(), &ca), b = read_pixels(decoded, &cb);
      const int used = std::min(ca, 3);
      REQUIRE(a.size() / ca == b.size() / cb);
      for (size_t p = 0; p < a.size() / ca; ++p) {
        for (int c = 0; c < cb; ++c) {
          const double d = double(a[p * ca + (used == 1 ? 0 : c)]) - b[p * cb + c];
          sum += d * d;
          ++count;
        }
      }
    }
    CHECK(std::sqrt(sum / count) == Approx(reported).epsilon(0.01));
  }
}

TEST_CASE("decode to a fixed layout and size", "[cli]") {
  TempDir dir;
  write_synthetic_equirect(dir / "a.exr", 64, 32);
  REQUIRE(run_sphc("encode " + (dir / "a.exr") + " -m cube:size=4 -o " + (dir / "a.sphc")).code == 0);
  REQUIRE(run_sphc("decode " + (dir / "a.sphc") + " --layout cross --size 16 -o " + (dir / "cross.exr")).code == 0);
  auto in = OIIO::ImageInput::open(dir / "cross.exr");
  REQUIRE(in);
  CHECK(in->spec().width == 64);
  CHECK(in->spec().height == 48);
  REQUIRE(run_sphc("decode " + (dir / "a.sphc") + " --layout equirect --size 20 -o " + (dir / "eq.exr")).code == 0);
  auto eq = OIIO::ImageInput::open(dir / "eq.exr");
  REQUIRE(eq);
  CHECK(eq->spec().width == 40);
  CHECK(eq->spec().height == 20);
}

TEST_CASE("corrupt blobs are refused with a message, a non-zero exit and no output", "[cli]") {
  TempDir dir;
  write_synthetic_equirect(dir / "a.exr", 32, 16);
  REQUIRE(run_sphc("encode " + (dir / "a.exr") + " -m cube:size=1 -o " + (dir / "a.sphc")).code == 0);
  const std::string blob = slurp(dir / "a.sphc");
  auto write = [&](const std::string& bytes) {
    std::ofstream(dir / "bad.sphc", std::ios::binary) << bytes;
  };
  // Every prefix and flip is refused by the library ([format] tests); here a sample of them
  // checks what the tool does with the refusal.
  for (size_t n : {size_t{0}, size_t{3}, size_t{4}, size_t{8}, size_t{10}, size_t{12}, size_t{20}, size_t{50},
                   blob.size() - 4, blob.size() - 1}) {
    write(blob.substr(0, n));
    const auto r = run_sphc("decode " + (dir / "bad.sphc") + " --layout cross --size 4 -o " + (dir / "out.exr"));
    INFO("prefix " << n);
    CHECK(r.code == 1);
    CHECK(!r.err.empty());
    CHECK(!exists(dir / "out.exr"));
  }
  for (size_t i = 0; i < blob.size(); i += 11) {
    std::string flipped = blob;
    flipped[i] = static_cast<char>(flipped[i] ^ 0x10);
    write(flipped);
    const auto r = run_sphc("info " + (dir / "bad.sphc"));
    INFO("flip at " << i);
    CHECK(r.code == 1);
    CHECK(!r.err.empty());
  }
}

TEST_CASE("an output that cannot be written leaves the old file intact", "[cli]") {
  TempDir dir;
  write_synthetic_equirect(dir / "a.exr", 32, 16);
  std::ofstream(dir / "keep.sphc") << "old contents";
  // A budget too small for any cube fails before anything is written.
  auto r = run_sphc("encode " + (dir / "a.exr") + " -m cube -b 20 -o " + (dir / "keep.sphc"));
  CHECK(r.code == 2);
  CHECK(slurp(dir / "keep.sphc") == "old contents");
  // An unreadable input fails without touching the output.
  r = run_sphc("encode " + (dir / "nope.exr") + " -m cube -b 1000 -o " + (dir / "keep.sphc"));
  CHECK(r.code == 1);
  CHECK(slurp(dir / "keep.sphc") == "old contents");
  // A folder we cannot write into.
  r = run_sphc("encode " + (dir / "a.exr") + " -m cube -b 1000 -o /proc/sphc-cannot-write.sphc");
  CHECK(r.code == 1);
  CHECK(r.err.find("sphc-cannot-write") != std::string::npos);
}

TEST_CASE("usage errors exit 2 with a clear message", "[cli]") {
  TempDir dir;
  write_synthetic_equirect(dir / "a.exr", 32, 16);
  auto r = run_sphc("encode " + (dir / "a.exr") + " -m nosuchmodel -b 1000 -o " + (dir / "x.sphc"));
  CHECK(r.code == 2);
  CHECK(r.err.find("unknown model") != std::string::npos);
  r = run_sphc("encode " + (dir / "a.exr") + " -m cube:bogus=1 -b 1000 -o " + (dir / "x.sphc"));
  CHECK(r.code == 2);
  CHECK(r.err.find("bogus") != std::string::npos);
  r = run_sphc("encode " + (dir / "a.exr") + " -m cube:size=64 -b 1000 -o " + (dir / "x.sphc"));
  CHECK(r.code == 2);
  CHECK(r.err.find("budget") != std::string::npos);
  r = run_sphc("encode " + (dir / "a.exr") + " -m cube -b 10 -o " + (dir / "x.sphc"));
  CHECK(r.code == 2);
  CHECK(r.err.find("too small") != std::string::npos);
  r = run_sphc("encode");
  CHECK(r.code == 2);
  CHECK(!exists(dir / "x.sphc"));
}

TEST_CASE("metrics exits 0 within the threshold, 1 over it, 2 on error", "[cli]") {
  TempDir dir;
  write_synthetic_equirect(dir / "a.exr", 64, 32);
  REQUIRE(run_sphc("encode " + (dir / "a.exr") + " -m cube:size=3 -o " + (dir / "a.sphc")).code == 0);
  REQUIRE(run_sphc("decode " + (dir / "a.sphc") + " --like " + (dir / "a.exr") + " -o " + (dir / "b.exr")).code == 0);
  auto r = run_sphc("metrics " + (dir / "a.exr") + " " + (dir / "b.exr") + " --json");
  REQUIRE(r.code == 0);
  const double rmse = nlohmann::json::parse(r.out)["rmse"].get<double>();
  CHECK(rmse > 0);
  CHECK(run_sphc("metrics " + (dir / "a.exr") + " " + (dir / "b.exr") + " --max-rmse " + std::to_string(rmse * 2)).code == 0);
  CHECK(run_sphc("metrics " + (dir / "a.exr") + " " + (dir / "b.exr") + " --max-rmse " + std::to_string(rmse / 2)).code == 1);
  CHECK(run_sphc("metrics " + (dir / "a.exr") + " " + (dir / "a.exr") + " --max-rmse 0").code == 0);
  CHECK(run_sphc("metrics " + (dir / "a.exr") + " " + (dir / "missing.exr")).code == 2);
}

TEST_CASE("info and models describe blobs and the registry", "[cli]") {
  TempDir dir;
  write_synthetic_equirect(dir / "a.exr", 32, 16);
  REQUIRE(run_sphc("encode " + (dir / "a.exr") + " -m cube:size=5 --precision f16 -o " + (dir / "a.sphc")).code == 0);
  auto r = run_sphc("info " + (dir / "a.sphc") + " --json");
  REQUIRE(r.code == 0);
  const auto info = nlohmann::json::parse(r.out);
  CHECK(info["model"] == "cube:size=5,fit=area");
  CHECK(info["precision"] == "f16");
  CHECK(info["bytes"].get<size_t>() == std::filesystem::file_size(dir / "a.sphc"));
  CHECK(info["payload_bytes"].get<size_t>() == 6 * 25 * 3 * 2);
  CHECK(info["parameters"]["area_deviation"].size() == 2);
  r = run_sphc("models --json");
  REQUIRE(r.code == 0);
  const auto models = nlohmann::json::parse(r.out);
  bool has_cube = false;
  for (const auto& m : models) has_cube |= m["name"] == "cube";
  CHECK(has_cube);
}
