// Image I/O on the real data sets in ../shared/data (skipped when absent): every kind loads,
// and the face conventions chosen in io_faces.cpp give far smaller seams than the alternatives.
#include <catch2/catch.hpp>

#include <filesystem>

#include "image/io.h"
#include "image/io_faces.h"
#include "io_test_util.h"

namespace fs = std::filesystem;
using namespace sphc;
using namespace sphc::io_test;

namespace {

// The cube with each face block-averaged by `factor`: star fields and NDFs are speckled at the
// texel scale, which hides the seams; averaging keeps the seams and removes the speckle. The
// internal and file texel grids coincide, so internal blocks are file blocks.
SphericalImage block_average(const SphericalImage& cube, int factor) {
  const int n = cube.width() / factor, channels = cube.channels();
  SphericalImage out = SphericalImage::cube(n, channels);
  for (int f = 0; f < 6; ++f) {
    for (int j = 0; j < cube.width(); ++j) {
      for (int i = 0; i < cube.width(); ++i) {
        float* o = out.pixel(out.index(f, i / factor, j / factor));
        for (int c = 0; c < channels; ++c) o[c] += cube.pixel(cube.index(f, i, j))[c] / (factor * factor);
      }
    }
  }
  return out;
}

// One way to put six stored face images together: file face g takes stored image source[g].
struct Assembly {
  const char* name;
  std::array<int, 6> source;
  std::array<FaceOrientation, 6> orientation;
};

struct SeamFigures {
  double chosen = 0, best_alternative = 0;
  std::string best_alternative_name;
};

// Reads `folder` with the library's convention, recovers the stored images and measures the
// seams of the chosen convention and of each alternative assembly.
SeamFigures seam_figures(const std::string& folder, const std::vector<Assembly>& alternatives, int factor) {
  Result<LoadedImage> loaded = read_spherical_image(folder);
  REQUIRE(loaded.ok());
  const FaceNaming* naming = find_face_naming(loaded->source.naming);
  REQUIRE(naming);
  const int n = loaded->image.width(), channels = loaded->image.channels();
  std::vector<RawImage> stored(6);
  FaceRegions chosen;
  for (int g = 0; g < 6; ++g) {
    stored[g].width = stored[g].height = n;
    stored[g].channels = channels;
    stored[g].data.assign(static_cast<size_t>(n) * n * channels, 0.0f);
    chosen[g] = FaceRegion{g, 0, 0, naming->orientation[g]};
  }
  cube_to_regions(loaded->image, chosen, stored);
  SeamFigures figures;
  figures.chosen = cube_seam_mismatch(block_average(loaded->image, factor));
  figures.best_alternative = 1e300;
  for (const Assembly& a : alternatives) {
    FaceRegions regions;
    for (int g = 0; g < 6; ++g) regions[g] = FaceRegion{a.source[g], 0, 0, a.orientation[g]};
    const double seam = cube_seam_mismatch(block_average(cube_from_regions(stored, regions, n, channels), factor));
    if (seam < figures.best_alternative) {
      figures.best_alternative = seam;
      figures.best_alternative_name = a.name;
    }
  }
  return figures;
}

constexpr FaceOrientation U{0, false}, Q{1, false}, Q3{3, false}, F{2, true};
constexpr std::array<int, 6> kAsNamed = {0, 1, 2, 3, 4, 5};

bool have_data(const std::string& path) {
  if (fs::exists(path)) return true;
  WARN("skipped: ../shared/data not found (" << path << ")");
  return false;
}

}  // namespace

TEST_CASE("real data: every kind of data set loads with its size, channels and naming", "[io][data]") {
  const std::string data = data_dir();
  if (!have_data(data)) return;
  struct Expected {
    std::string path;
    Layout layout;
    int width, channels;
    std::string naming, prefix;
  };
  const Expected sets[] = {
      {data + "/hdr/pmndrs-apartment.exr", Layout::kEquirect, 512, 3, "", ""},
      {data + "/hdr/open3d-default", Layout::kFaces, 256, 3, "px", "default_"},
      {data + "/ndf/cow", Layout::kFaces, 128, 1, "px", "cow_"},
      {data + "/ldr/irrlicht/irrlicht2_up.jpg", Layout::kFaces, 512, 3, "quake", "irrlicht2_"},
      {data + "/ldr/redeclipse-skyboxes-sunsetflat", Layout::kFaces, 512, 3, "quake", "sunsetflat_"},
      {data + "/ldr/cesium-tycho2-stars", Layout::kFaces, 1024, 3, "pxmx", "tycho2t3_80_"},
      {data + "/ldr/stellarium-milkyway.png", Layout::kEquirect, 2048, 3, "", ""},  // RGBA: alpha dropped
  };
  for (const Expected& e : sets) {
    if (!fs::exists(e.path)) continue;
    Result<LoadedImage> r = read_spherical_image(e.path);
    INFO(e.path << ": " << r.status().message());
    REQUIRE(r.ok());
    CHECK(r->source.layout == e.layout);
    CHECK(r->image.width() == e.width);
    CHECK(r->image.channels() == e.channels);
    CHECK(r->source.naming == e.naming);
    CHECK(r->source.prefix == e.prefix);
  }
}

TEST_CASE("real data: the px naming (open3d) is the plain OpenGL convention", "[io][data]") {
  const std::string folder = data_dir() + "/hdr/open3d-brightday";
  if (!have_data(folder)) return;
  const std::vector<Assembly> alternatives = {
      {"every face flipped vertically", kAsNamed, {F, F, F, F, F, F}},
      {"+Y and -Y turned a quarter", kAsNamed, {U, U, Q, Q3, U, U}},
      {"px and nx swapped", {1, 0, 2, 3, 4, 5}, {U, U, U, U, U, U}},
      {"pz and nz swapped", {0, 1, 2, 3, 5, 4}, {U, U, U, U, U, U}},
  };
  const SeamFigures s = seam_figures(folder, alternatives, 1);
  INFO("chosen " << s.chosen << ", best alternative " << s.best_alternative << " (" << s.best_alternative_name << ")");
  CHECK(s.chosen < 0.5 * s.best_alternative);
}

TEST_CASE("real data: the Quake naming (Red Eclipse) puts ft on +X, rt on +Z, no face turned", "[io][data]") {
  const std::string folder = data_dir() + "/ldr/redeclipse-jwin-space";
  if (!have_data(folder)) return;
  // File order of the stored images: ft bk up dn rt lf (io_faces.cpp).
  const std::vector<Assembly> alternatives = {
      {"rt lf up dn ft bk on +X..-Z as listed", {4, 5, 2, 3, 0, 1}, {U, U, U, U, U, U}},
      {"lf and rt swapped (irrlicht)", {0, 1, 2, 3, 5, 4}, {U, U, U, U, U, U}},
      {"ft and bk swapped", {1, 0, 2, 3, 4, 5}, {U, U, U, U, U, U}},
      {"up and dn turned a quarter", kAsNamed, {U, U, Q, Q3, U, U}},
      {"up and dn turned by a half", kAsNamed, {U, U, {2, false}, {2, false}, U, U}},
  };
  const SeamFigures s = seam_figures(folder, alternatives, 1);
  INFO("chosen " << s.chosen << ", best alternative " << s.best_alternative << " (" << s.best_alternative_name << ")");
  CHECK(s.chosen < 0.5 * s.best_alternative);
}

TEST_CASE("real data: irrlicht's Quake-named set has lf and rt the other way round", "[io][data]") {
  // Documented exception (docs/layouts.md): the convention follows the 10 Red Eclipse sets.
  const std::string folder = data_dir() + "/ldr/irrlicht";
  if (!have_data(folder)) return;
  const SeamFigures s = seam_figures(folder, {{"lf and rt swapped", {0, 1, 2, 3, 5, 4}, {U, U, U, U, U, U}}}, 1);
  INFO("chosen " << s.chosen << ", swapped " << s.best_alternative);
  CHECK(s.best_alternative < 0.5 * s.chosen);
}

TEST_CASE("real data: the px/mx naming (Cesium) is OpenGL with every face flipped vertically", "[io][data]") {
  const std::string folder = data_dir() + "/ldr/cesium-tycho2-stars";
  if (!have_data(folder)) return;
  const std::vector<Assembly> alternatives = {
      {"not flipped", kAsNamed, {U, U, U, U, U, U}},
      {"flipped, px and mx swapped", {1, 0, 2, 3, 4, 5}, {F, F, F, F, F, F}},
      {"flipped, pz and mz swapped", {0, 1, 2, 3, 5, 4}, {F, F, F, F, F, F}},
      {"flipped, py and my turned a quarter", kAsNamed, {F, F, {1, true}, {3, true}, F, F}},
  };
  // A star field: the seams show once the speckle of single stars is averaged away (16x16).
  const SeamFigures s = seam_figures(folder, alternatives, 16);
  INFO("chosen " << s.chosen << ", best alternative " << s.best_alternative << " (" << s.best_alternative_name << ")");
  CHECK(s.chosen < 0.7 * s.best_alternative);
}
