// The two image backends (lib/image/raster_file.h): EXR read in-process through OpenEXR gives
// exactly what the OpenImageIO module gives for every kind of EXR; other formats still read
// through the module; a missing module is a clear error, and EXR needs no module.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include <Imath/half.h>
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "cli/cli_runner.h"
#include "image/exr_file.h"
#include "image/io.h"
#include "image/oiio_module.h"
#include "io_test_util.h"

namespace fs = std::filesystem;
using namespace sphc;
using namespace sphc::io_test;

namespace {

// What to put in a test EXR: channel names and types, size, data window origin, tiling.
struct ExrSpec {
  std::vector<std::string> names;
  Imf::PixelType type = Imf::FLOAT;
  int width = 16, height = 8;
  int x0 = 0, y0 = 0;           // data window origin; the display window stays at (0, 0)
  bool tiled = false, mipmapped = false;
  Imf::Compression compression = Imf::ZIP_COMPRESSION;  // ZIP and ZIPS scanlines take the fast path
  bool noise = false;  // values zlib cannot compress, so the chunks are stored as they are
};

// A distinct value per channel and pixel, negative and above 1 for floats, near 2^32 for uint.
double test_value(int c, int x, int y) { return (c + 1) * 0.75 + x * 0.125 - y * 0.5; }
double noise_value(int c, int x, int y) {
  uint32_t h = static_cast<uint32_t>(c * 73856093 ^ x * 19349663 ^ y * 83492791);
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return (static_cast<double>(h) / 4294967296.0 - 0.5) * 1e4;
}

// The samples of one channel in the data window, as `type` stored them.
std::vector<char> channel_samples(const ExrSpec& spec, int c, int width, int height) {
  const size_t bytes = spec.type == Imf::HALF ? 2 : 4;
  std::vector<char> out(static_cast<size_t>(width) * height * bytes);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double v = spec.noise ? noise_value(c, x, y) : test_value(c, x, y);
      char* p = &out[(static_cast<size_t>(y) * width + x) * bytes];
      if (spec.type == Imf::HALF) {
        const uint16_t bits = Imath::half(static_cast<float>(v)).bits();
        std::memcpy(p, &bits, 2);
      } else if (spec.type == Imf::FLOAT) {
        const float f = static_cast<float>(v);
        std::memcpy(p, &f, 4);
      } else {
        const uint32_t u = 4000000000u + static_cast<uint32_t>(1000 * c + 37 * x + 101 * y);
        std::memcpy(p, &u, 4);
      }
    }
  }
  return out;
}

void write_test_exr(const std::string& path, const ExrSpec& spec) {
  const Imath::Box2i data(Imath::V2i(spec.x0, spec.y0), Imath::V2i(spec.x0 + spec.width - 1, spec.y0 + spec.height - 1));
  const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(spec.width + 9, spec.height + 3));
  Imf::Header header(display, data);
  header.compression() = spec.compression;
  for (const std::string& name : spec.names) header.channels().insert(name, Imf::Channel(spec.type));
  auto frame_for = [&](int width, int height, const Imath::Box2i& window, std::vector<std::vector<char>>& storage) {
    Imf::FrameBuffer frame;
    const size_t bytes = spec.type == Imf::HALF ? 2 : 4;
    storage.clear();
    for (size_t c = 0; c < spec.names.size(); ++c) {
      storage.push_back(channel_samples(spec, static_cast<int>(c), width, height));
      frame.insert(spec.names[c], Imf::Slice::Make(spec.type, storage.back().data(), window, bytes, bytes * width));
    }
    return frame;
  };
  std::vector<std::vector<char>> storage;
  if (!spec.tiled) {
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(frame_for(spec.width, spec.height, data, storage));
    file.writePixels(spec.height);
    return;
  }
  header.setTileDescription(Imf::TileDescription(5, 3, spec.mipmapped ? Imf::MIPMAP_LEVELS : Imf::ONE_LEVEL));
  Imf::TiledOutputFile file(path.c_str(), header);
  for (int level = 0; level < file.numLevels(); ++level) {
    const Imath::Box2i window = file.dataWindowForLevel(level);
    const int w = window.max.x - window.min.x + 1, h = window.max.y - window.min.y + 1;
    file.setFrameBuffer(frame_for(w, h, window, storage));
    file.writeTiles(0, file.numXTiles(level) - 1, 0, file.numYTiles(level) - 1, level);
  }
}

// Every channel of `path` through `input`, in file channel order.
std::vector<float> all_channels(RasterInput& input) {
  const RasterHeader& h = input.header();
  std::vector<int> channels(h.channels);
  std::iota(channels.begin(), channels.end(), 0);
  std::vector<float> pixels(static_cast<size_t>(h.width) * h.height * h.channels);
  const Status read = input.read(channels, pixels.data());
  INFO(read.message());
  REQUIRE(read.ok());
  return pixels;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

}  // namespace

TEST_CASE("EXR read through OpenEXR matches the OpenImageIO module: types, channels, tiles, data windows", "[io]") {
  const fs::path dir = scratch_folder("exr_backends");
  struct Case {
    const char* what;
    ExrSpec spec;
    int expected_alpha;
    int first = 0;  // which of spec.names comes first in OpenImageIO's order
  };
  const std::vector<Case> cases = {
      {"float RGB", {{"R", "G", "B"}}, -1},
      {"half RGB", {{"R", "G", "B"}, Imf::HALF}, -1},
      {"float Y", {{"Y"}}, -1},
      {"half Y", {{"Y"}, Imf::HALF}, -1},
      {"float RGBA", {{"R", "G", "B", "A"}}, 3},
      {"half RGBA", {{"R", "G", "B", "A"}, Imf::HALF}, 3},
      {"float YA", {{"Y", "A"}}, 1},
      {"half two colours", {{"R", "G"}, Imf::HALF}, -1},
      {"uint RGB", {{"R", "G", "B"}, Imf::UINT}, -1},
      // Unlayered first, then by rank: alpha, Z, mask; then diffuse.R, G, B.
      {"layered and odd names", {{"diffuse.R", "diffuse.G", "diffuse.B", "mask", "Z", "alpha"}}, 0, 5},
      {"tiled float", {{"R", "G", "B"}, Imf::FLOAT, 17, 9, 0, 0, true}, -1},
      {"tiled mipmapped half", {{"R", "G", "B", "A"}, Imf::HALF, 16, 8, 0, 0, true, true}, 3},
      {"data window offset", {{"R", "G", "B"}, Imf::FLOAT, 16, 8, 5, -3}, -1},
      {"tiled data window offset", {{"R", "G", "B"}, Imf::HALF, 12, 6, -2, 7, true}, -1},
      {"zips half RGBA", {{"R", "G", "B", "A"}, Imf::HALF, 16, 8, 0, 0, false, false, Imf::ZIPS_COMPRESSION}, 3},
      {"piz float", {{"R", "G", "B"}, Imf::FLOAT, 16, 8, 1, 1, false, false, Imf::PIZ_COMPRESSION}, -1},
      {"uncompressed half", {{"Y"}, Imf::HALF, 16, 8, 0, 0, false, false, Imf::NO_COMPRESSION}, -1},
      {"incompressible zip float", {{"R", "G", "B"}, Imf::FLOAT, 64, 32, 0, 0, false, false, Imf::ZIP_COMPRESSION, true}, -1},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    const std::string path = (dir / (std::string("t") + std::to_string(&c - cases.data()) + ".exr")).string();
    write_test_exr(path, c.spec);
    REQUIRE(is_exr_file(path));
    Result<std::unique_ptr<RasterInput>> ours = open_exr(path);
    Result<std::unique_ptr<RasterInput>> oiio = open_with_oiio_module(path);
    INFO(ours.status().message() << " / " << oiio.status().message());
    REQUIRE(ours.ok());
    REQUIRE(oiio.ok());
    const RasterHeader &a = (*ours)->header(), &b = (*oiio)->header();
    CHECK(a.width == c.spec.width);
    CHECK(a.height == c.spec.height);
    CHECK(a.channels == static_cast<int>(c.spec.names.size()));
    CHECK(a.alpha_channel == c.expected_alpha);
    CHECK(a.width == b.width);
    CHECK(a.height == b.height);
    CHECK(a.channels == b.channels);
    CHECK(a.alpha_channel == b.alpha_channel);
    const std::vector<float> mine = all_channels(**ours), theirs = all_channels(**oiio);
    CHECK(same_bits(mine, theirs));
    // And what was stored: the first data-window pixel of the first channel in OpenImageIO's
    // order, and the last pixel.
    if (c.spec.type == Imf::FLOAT && !c.spec.noise) {
      CHECK(mine[0] == static_cast<float>(test_value(c.first, 0, 0)));
      CHECK(mine[mine.size() - a.channels] ==
            static_cast<float>(test_value(c.first, c.spec.width - 1, c.spec.height - 1)));
    } else if (c.spec.type == Imf::UINT) {
      CHECK(mine[0] == Approx(4000000000.0 / 4294967295.0).epsilon(1e-6));
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("a truncated or damaged ZIP EXR is a clear error naming the file, never a crash", "[io]") {
  // The fast ZIP path (exr_zip_scanlines.h) inflates chunks itself: its failures must surface
  // like OpenEXR's own. A smooth 2:1 equirect, so that its chunks are compressed.
  const fs::path dir = scratch_folder("exr_damaged");
  const std::string good = (dir / "good.exr").string();
  ExrSpec spec{{"R", "G", "B"}, Imf::HALF, 64, 32};
  write_test_exr(good, spec);
  REQUIRE(read_spherical_image(good).ok());
  std::ifstream in(good, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(bytes.size() > 600);
  auto write = [&](const std::string& path, const std::vector<char>& content) {
    std::ofstream out(path, std::ios::binary);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
  };
  const std::string truncated = (dir / "truncated.exr").string();
  write(truncated, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(bytes.size() - 40)));
  auto r = read_spherical_image(truncated);
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.status().message(), Catch::Contains(truncated));
  // Chunk bytes overwritten (past the header and offset table): refused or read, never a crash.
  std::mt19937 rng(12);
  int refused = 0;
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<char> damaged = bytes;
    for (int k = 0; k < 8; ++k) damaged[bytes.size() / 2 + rng() % (bytes.size() / 2)] = static_cast<char>(rng());
    const std::string path = (dir / "damaged.exr").string();
    write(path, damaged);
    auto d = read_spherical_image(path);
    if (!d.ok()) {
      ++refused;
      CHECK_THAT(d.status().message(), Catch::Contains(path));
    }
  }
  CHECK(refused > 0);
}

TEST_CASE("a spherical image in an EXR with a data window offset reads its data window", "[io]") {
  const fs::path dir = scratch_folder("exr_window");
  const std::string path = (dir / "sky.exr").string();
  write_test_exr(path, {{"R", "G", "B", "A"}, Imf::HALF, 16, 8, 3, 2});
  Result<LoadedImage> loaded = read_spherical_image(path);
  INFO(loaded.status().message());
  REQUIRE(loaded.ok());
  CHECK(loaded->image.geometry() == ImageGeometry::kEquirect);
  CHECK(loaded->image.width() == 16);
  CHECK(loaded->image.channels() == 3);  // alpha dropped
  CHECK(loaded->source.file_channels == 4);
  const float* last = loaded->image.data().data() + loaded->image.data().size() - 3;
  for (int c = 0; c < 3; ++c) CHECK(last[c] == static_cast<float>(Imath::half(static_cast<float>(test_value(c, 15, 7)))));
  fs::remove_all(dir);
}

TEST_CASE("EXR written in-process reads back exactly through both backends, the same bytes every time", "[io]") {
  const fs::path dir = scratch_folder("exr_write");
  for (int channels : {1, 3}) {
    SphericalImage image = SphericalImage::equirect(32, 16, channels);
    image.fill([&](const Vec3& d, float* out) {
      for (int c = 0; c < channels; ++c) out[c] = static_cast<float>(d.x * 3 - d.z * (c + 1) + 0.1 * c);
    });
    const std::string a = (dir / "a.exr").string(), b = (dir / "b.exr").string();
    REQUIRE(write_spherical_image(image, a, Layout::kEquirect).ok());
    REQUIRE(write_spherical_image(image, b, Layout::kEquirect).ok());
    CHECK(test::slurp(a) == test::slurp(b));
    Result<std::unique_ptr<RasterInput>> ours = open_exr(a);
    Result<std::unique_ptr<RasterInput>> oiio = open_with_oiio_module(a);
    REQUIRE(ours.ok());
    REQUIRE(oiio.ok());
    CHECK((*ours)->header().channels == channels);
    const std::vector<float> mine = all_channels(**ours);
    CHECK(mine == image.data());
    CHECK(same_bits(mine, all_channels(**oiio)));
  }
  fs::remove_all(dir);
}

TEST_CASE("the bundled JPEG samples still read through the OpenImageIO module", "[io]") {
  const std::string folder = test::source_path("samples/quake-redeclipse-sunsetflat");
  Result<LoadedImage> loaded = read_spherical_image(folder);
  INFO(loaded.status().message());
  REQUIRE(loaded.ok());
  CHECK(loaded->source.naming == "quake");
  CHECK(loaded->image.channels() == 3);
  CHECK(loaded->source.extension == ".jpg");
  const auto [lo, hi] = std::minmax_element(loaded->image.data().begin(), loaded->image.data().end());
  CHECK(*lo >= 0.0f);
  CHECK(*hi <= 1.0f);
  CHECK(*hi - *lo > 0.5f);  // a real sky, not a blank read
  CHECK_FALSE(is_exr_file(loaded->source.face_files[0]));
}

TEST_CASE("without the OpenImageIO module a JPEG is a clear error naming the file, and EXR still reads", "[io][cli]") {
  test::TempDir dir;
  const std::string jpeg = test::source_path("samples/quake-redeclipse-sunsetflat/sunsetflat_ft.jpg");
  const std::string exr = test::source_path("samples/equirect-pmndrs-apartment/apartment.exr");
  // Each run gets the variable in its own environment; this process's module is not touched.
  auto run_with_module = [&](const std::string& module, const std::string& args) {
    return test::run_sphc(args + " --no-metrics -m sh:bands=2 -o " + (dir / "out.sphc"), "SPHC_OIIO_MODULE=" + module);
  };
  const std::string missing = dir / "no-such-module.so";
  test::RunResult r = run_with_module(missing, "encode " + jpeg);
  CHECK(r.code != 0);
  CHECK(r.err.find("sunsetflat_ft.jpg") != std::string::npos);
  CHECK(r.err.find("OpenImageIO module") != std::string::npos);
  CHECK(r.err.find("no-such-module.so") != std::string::npos);
  // A shared object that is not the module is refused by its missing interface, not called.
  r = run_with_module("libm.so.6", "encode " + jpeg);
  CHECK(r.code != 0);
  CHECK(r.err.find("not an sphc OpenImageIO module") != std::string::npos);
  r = run_with_module(missing, "encode " + exr);
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(fs::file_size(dir / "out.sphc") > 0);
}

TEST_CASE("the sphc binary does not link OpenImageIO", "[cli]") {
  test::TempDir dir;
  const std::string listing = dir / "ldd.txt";
  REQUIRE(std::system(("ldd " + std::string(SPHC_BINARY) + " > " + listing).c_str()) == 0);
  const std::string libraries = test::slurp(listing);
  CHECK(libraries.find("libOpenEXR") != std::string::npos);  // the listing is real
  CHECK(libraries.find("OpenImageIO") == std::string::npos);
}
