// `cmake --install` gives a working sphc: the binary finds its OpenImageIO module in the
// installed tree (lib/sphc/ beside bin/), not only through the build tree's compiled-in path.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_runner.h"

using namespace sphc::test;

TEST_CASE("an installed sphc loads its own OpenImageIO module and reads a JPEG cube map", "[cli]") {
  TempDir dir;
  const std::string prefix = dir / "prefix";
  const RunResult install = run_command(std::string(SPHC_CMAKE_COMMAND) + " --install " + SPHC_BUILD_DIR +
                                        " --prefix " + prefix);
  INFO(install.out << install.err);
  REQUIRE(install.code == 0);
  const std::string sphc = prefix + "/bin/sphc", module = prefix + "/lib/sphc/libsphc_oiio.so";
  REQUIRE(exists(sphc));
  REQUIRE(exists(module));

  const RunResult formats = run_command(sphc + " formats --json");
  INFO(formats.out << formats.err);
  REQUIRE(formats.code == 0);
  CHECK(nlohmann::json::parse(formats.out)["oiio_module"] == module);

  // A non-EXR input goes through the module: the installed binary encodes and decodes it.
  const std::string blob = dir / "stars.sphc", back = dir / "back.png";
  const RunResult encode = run_command(sphc + " encode " + source_path("samples/pxmx-cesium-tycho2-stars") +
                                       " -m cube -b 1024 --no-metrics -q -o " + blob);
  INFO(encode.err);
  REQUIRE(encode.code == 0);
  const RunResult decode = run_command(sphc + " decode " + blob + " --layout cross --size 32 -q -o " + back);
  INFO(decode.err);
  REQUIRE(decode.code == 0);
  CHECK(std::filesystem::file_size(back) > 0);
}

TEST_CASE("sphc formats exits 1 and says where it looked when the OpenImageIO module is missing", "[cli]") {
  TempDir dir;
  const std::string missing = dir / "libsphc_oiio.so";
  const RunResult r = run_sphc("formats --json", "SPHC_OIIO_MODULE=" + missing);
  INFO(r.out << r.err);
  CHECK(r.code == 1);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["oiio_module"].is_null());
  CHECK(j["oiio_module_error"].get<std::string>().find(missing) != std::string::npos);
  CHECK(run_sphc("formats", "").code == 0);
}
