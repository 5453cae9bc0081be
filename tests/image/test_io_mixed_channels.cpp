#include <OpenImageIO/imageio.h>

#include <catch2/catch.hpp>
#include <vector>

#include "cli/cli_runner.h"
#include "image/io.h"

using namespace sphc;

TEST_CASE("a gray face among colour faces is promoted to colour", "[io]") {
  test::TempDir dir;
  const char* names[6] = {"px", "nx", "py", "ny", "pz", "nz"};
  for (int f = 0; f < 6; ++f) {
    const int channels = f == 3 ? 1 : 3;  // ny (the floor) is gray, as in Red Eclipse's jojo-city
    std::vector<float> pixels(4 * 4 * channels, 0.25f * (f + 1) / 6.0f);
    const std::string path = dir / (std::string("sky_") + names[f] + ".exr");
    auto out = OIIO::ImageOutput::create(path);
    REQUIRE(out);
    REQUIRE(out->open(path, OIIO::ImageSpec(4, 4, channels, OIIO::TypeDesc::FLOAT)));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
    out->close();
  }
  auto loaded = read_spherical_image(dir.path().string());
  INFO((loaded.ok() ? "" : loaded.status().message()));
  REQUIRE(loaded.ok());
  CHECK(loaded->image.channels() == 3);
  // The gray face's value appears in all three channels at its direction (file -Y = internal -Z).
  float v[3];
  loaded->image.lookup(Vec3(0, 0, -1), v);
  CHECK(v[0] == Approx(0.25f * 4 / 6.0f));
  CHECK(v[1] == v[0]);
  CHECK(v[2] == v[0]);
}

TEST_CASE("real data: a Quake skybox with a gray face loads as colour", "[io][data]") {
  const std::string set = test::shared_data("ldr/redeclipse-jojo-city");
  if (!test::exists(set)) {
    WARN("skipped: ../shared/data not found");
    return;
  }
  auto loaded = read_spherical_image(set);
  INFO((loaded.ok() ? "" : loaded.status().message()));
  REQUIRE(loaded.ok());
  CHECK(loaded->image.channels() == 3);
  CHECK(loaded->source.naming == "quake");
}
