// Image I/O: every kind of bad input gets a clear error naming the file; writes are atomic.
#include <catch2/catch.hpp>
#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <limits>

#include "image/io.h"
#include "io_test_util.h"

namespace fs = std::filesystem;
using namespace sphc;
using namespace sphc::io_test;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Reads `path` and expects a failure whose message names `path` and says `problem`.
void expect_error(const std::string& path, const std::string& named, const std::string& problem,
                  const ReadOptions& options = {}) {
  Result<LoadedImage> r = read_spherical_image(path, options);
  INFO("reading " << path << " gave: " << r.status().message());
  REQUIRE_FALSE(r.ok());
  CHECK(contains(r.status().message(), named));
  CHECK(contains(r.status().message(), problem));
}

}  // namespace

TEST_CASE("a missing or unreadable file is an I/O error naming it", "[io]") {
  const fs::path dir = scratch_folder("missing");
  expect_error((dir / "nothing.exr").string(), "nothing.exr", "no such file");
  const std::string garbage = (dir / "garbage.png").string();
  REQUIRE(write_file_atomic(garbage, {1, 2, 3, 4, 5, 6, 7, 8}).ok());
  expect_error(garbage, "garbage.png", "cannot read image");
  CHECK(read_spherical_image(garbage).status().code() == ErrorCode::kIo);
  fs::remove_all(dir);
}

TEST_CASE("an image of no known aspect ratio is refused, and a forced layout must fit", "[io]") {
  const fs::path dir = scratch_folder("aspect");
  const std::string odd = (dir / "odd.exr").string();
  REQUIRE(write_spherical_image(SphericalImage::equirect(5, 3, 1), odd, Layout::kEquirect).ok());
  expect_error(odd, "odd.exr", "unrecognized layout: 5x3");
  // A 2:1 file read as a cross.
  const std::string wide = (dir / "wide.exr").string();
  REQUIRE(write_spherical_image(SphericalImage::equirect(8, 4, 1), wide, Layout::kEquirect).ok());
  ReadOptions as_cross;
  as_cross.layout = Layout::kHorizontalCross;
  expect_error(wide, "wide.exr", "layout hcross needs a 4:3 image, the file is 8x4", as_cross);
  // A 2:1 image of height 1 is too small to be a map.
  const std::string tiny = (dir / "tiny.exr").string();
  REQUIRE(write_spherical_image(SphericalImage::equirect(2, 1, 1), tiny, Layout::kEquirect).ok());
  expect_error(tiny, "tiny.exr", "below the minimum of 2");
  fs::remove_all(dir);
}

TEST_CASE("faces of different sizes, non-square faces and 1x1 faces are refused", "[io]") {
  const fs::path dir = scratch_folder("faces");
  REQUIRE(write_spherical_image(SphericalImage::cube(4, 1), (dir / "a").string(), Layout::kFaces).ok());
  REQUIRE(write_spherical_image(SphericalImage::cube(8, 1), (dir / "b").string(), Layout::kFaces).ok());
  fs::copy_file(dir / "b" / "nz.exr", dir / "a" / "nz.exr", fs::copy_options::overwrite_existing);
  expect_error((dir / "a").string(), "nz.exr", "faces differ in size (8x8 here, 4x4");
  // Non-square: an 8x4 image named as a face.
  REQUIRE(write_spherical_image(SphericalImage::equirect(8, 4, 1), (dir / "b" / "py.exr").string(), Layout::kEquirect).ok());
  expect_error((dir / "b").string(), "py.exr", "face is not square (8x4)");
  // 1x1 faces.
  REQUIRE(write_spherical_image(SphericalImage::cube(1, 1), (dir / "c").string(), Layout::kFaces).ok());
  expect_error((dir / "c").string(), "px.exr", "face size 1 is below the minimum of 2");
  // A single file's face size too.
  REQUIRE(write_spherical_image(SphericalImage::cube(1, 1), (dir / "strip.exr").string(), Layout::kHorizontalStrip).ok());
  expect_error((dir / "strip.exr").string(), "strip.exr", "face size 1 is below the minimum of 2");
  fs::remove_all(dir);
}

TEST_CASE("an image over max_pixels is refused from its header", "[io]") {
  const fs::path dir = scratch_folder("budget");
  REQUIRE(write_spherical_image(SphericalImage::cube(16, 3), (dir / "cross.exr").string(), Layout::kHorizontalCross).ok());
  REQUIRE(write_spherical_image(SphericalImage::cube(16, 3), (dir / "faces").string(), Layout::kFaces).ok());
  ReadOptions small;
  small.max_pixels = 1000;
  expect_error((dir / "cross.exr").string(), "cross.exr", "3072 pixels exceed the limit of 1000", small);
  // Six 256-pixel faces: the fourth passes the limit.
  expect_error((dir / "faces").string(), "faces", "1024 pixels exceed the limit of 1000", small);
  small.max_pixels = 6 * 256;
  CHECK(read_spherical_image((dir / "faces").string(), small).ok());
  // A header that claims a huge image is refused before its (absent) pixels are read: a PFM
  // header of 100000 x 100000 floats with no pixel data after it.
  const std::string header = "PF\n100000 100000\n-1.0\n";
  const std::string huge = (dir / "huge.pfm").string();
  REQUIRE(write_file_atomic(huge, std::vector<uint8_t>(header.begin(), header.end())).ok());
  Result<LoadedImage> r = read_spherical_image(huge);
  INFO(r.status().message());
  REQUIRE_FALSE(r.ok());
  CHECK(contains(r.status().message(), "huge.pfm"));
  CHECK(contains(r.status().message(), "10000000000 pixels exceed the limit"));
  fs::remove_all(dir);
}

TEST_CASE("NaN and Inf texels are an error with the first bad pixel, or replaced on request", "[io]") {
  const fs::path dir = scratch_folder("nonfinite");
  SphericalImage equirect = SphericalImage::equirect(8, 4, 3);
  equirect.fill([](const Vec3& d, float* out) { out[0] = out[1] = out[2] = static_cast<float>(d.z); });
  equirect.pixel(equirect.index(0, 5, 2))[1] = std::numeric_limits<float>::quiet_NaN();
  equirect.pixel(equirect.index(0, 6, 3))[2] = std::numeric_limits<float>::infinity();
  equirect.pixel(equirect.index(0, 7, 3))[2] = -std::numeric_limits<float>::infinity();
  const std::string path = (dir / "bad.exr").string();
  REQUIRE(write_spherical_image(equirect, path, Layout::kEquirect).ok());
  expect_error(path, "bad.exr", "non-finite texel (NaN) at x=5, y=2, channel 1");
  ReadOptions replace;
  replace.non_finite = NonFinite::kReplace;
  Result<LoadedImage> r = read_spherical_image(path, replace);
  REQUIRE(r.ok());
  float largest = 0;
  for (size_t p = 0; p < equirect.pixel_count(); ++p) {
    if (std::isfinite(equirect.pixel(p)[2])) largest = std::max(largest, std::abs(equirect.pixel(p)[2]));
  }
  CHECK(r->image.pixel(r->image.index(0, 5, 2))[1] == 0.0f);
  CHECK(r->image.pixel(r->image.index(0, 6, 3))[2] == largest);
  CHECK(r->image.pixel(r->image.index(0, 7, 3))[2] == -largest);
  for (float v : r->image.data()) REQUIRE(std::isfinite(v));
  fs::remove_all(dir);
}

TEST_CASE("a folder with missing faces or two namings is refused, naming what is wrong", "[io]") {
  const fs::path dir = scratch_folder("sets");
  const SphericalImage cube = SphericalImage::cube(4, 1);
  REQUIRE(write_spherical_image(cube, (dir / "set").string(), Layout::kFaces).ok());
  fs::remove(dir / "set" / "ny.exr");
  expect_error((dir / "set").string(), "set", "incomplete face set (naming px \"*.exr\"): missing ny.exr");
  // One face file of an incomplete set says so too, rather than "unknown layout".
  expect_error((dir / "set" / "px.exr").string(), "px.exr", "missing ny.exr");
  // Two complete sets of different namings in one folder.
  REQUIRE(write_spherical_image(cube, (dir / "two").string(), Layout::kFaces).ok());
  ImageSource like;
  like.layout = Layout::kFaces;
  like.naming = "posx";
  like.extension = ".exr";
  REQUIRE(write_spherical_image(cube, (dir / "two").string(), Layout::kFaces, &like).ok());
  expect_error((dir / "two").string(), "two", "conflicting face sets");
  expect_error((dir / "empty_has_none").string(), "empty_has_none", "no such file");
  fs::create_directories(dir / "empty");
  expect_error((dir / "empty").string(), "empty", "no face files");
  fs::remove_all(dir);
}

TEST_CASE("writing refuses what it cannot write and leaves existing files intact on failure", "[io]") {
  const fs::path dir = scratch_folder("atomic");
  const SphericalImage cube = smooth_cube(32);
  // Unknown extension, missing folder, equirect image for a cube layout.
  Status s = write_spherical_image(cube, (dir / "x.xyz").string(), Layout::kHorizontalCross);
  CHECK(contains(s.message(), "unknown image extension \".xyz\""));
  s = write_spherical_image(cube, (dir / "no" / "x.exr").string(), Layout::kHorizontalCross);
  CHECK(contains(s.message(), "does not exist"));
  s = write_spherical_image(SphericalImage::equirect(8, 4, 1), (dir / "c.exr").string(), Layout::kHorizontalCross);
  CHECK(contains(s.message(), "needs a cube image"));

  // A write that fails part way (the file-size limit is hit; root ignores permissions, not
  // that) leaves the existing file as it was and no temporary file behind.
  const std::string path = (dir / "map.exr").string();
  const std::vector<uint8_t> old_bytes(100, 7);
  REQUIRE(write_file_atomic(path, old_bytes).ok());
  rlimit saved{};
  REQUIRE(getrlimit(RLIMIT_FSIZE, &saved) == 0);
  auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit limited = saved;
  limited.rlim_cur = 4096;
  REQUIRE(setrlimit(RLIMIT_FSIZE, &limited) == 0);
  const Status image_status = write_spherical_image(cube, path, Layout::kHorizontalCross);
  const Status bytes_status = write_file_atomic(path, std::vector<uint8_t>(10000, 1));
  REQUIRE(setrlimit(RLIMIT_FSIZE, &saved) == 0);
  std::signal(SIGXFSZ, old_handler);
  CHECK_FALSE(image_status.ok());
  CHECK(contains(image_status.message(), "map.exr"));
  CHECK_FALSE(bytes_status.ok());
  Result<std::vector<uint8_t>> now = read_file(path);
  REQUIRE(now.ok());
  CHECK(*now == old_bytes);
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file();
  CHECK(entries == 1);
  // Without the limit the same write replaces the file.
  REQUIRE(write_spherical_image(cube, path, Layout::kHorizontalCross).ok());
  CHECK(read_spherical_image(path).ok());
  fs::remove_all(dir);
}

TEST_CASE("write_file_atomic and read_file round trip, read_file refuses files over max_bytes", "[io]") {
  const fs::path dir = scratch_folder("bytes");
  const std::string path = (dir / "blob.bin").string();
  std::vector<uint8_t> bytes(1000);
  for (size_t k = 0; k < bytes.size(); ++k) bytes[k] = static_cast<uint8_t>(k * 31);
  REQUIRE(write_file_atomic(path, bytes).ok());
  Result<std::vector<uint8_t>> back = read_file(path);
  REQUIRE(back.ok());
  CHECK(*back == bytes);
  REQUIRE(write_file_atomic(path, {}).ok());  // replacing with an empty file
  CHECK(read_file(path)->empty());
  REQUIRE(write_file_atomic(path, bytes).ok());
  Result<std::vector<uint8_t>> limited = read_file(path, 999);
  REQUIRE_FALSE(limited.ok());
  CHECK(contains(limited.status().message(), "blob.bin: 1000 bytes exceed the limit of 999"));
  CHECK(contains(read_file((dir / "none").string()).status().message(), "no such file"));
  CHECK(contains(write_file_atomic((dir / "no" / "f").string(), bytes).message(), "does not exist"));
  fs::remove_all(dir);
}
