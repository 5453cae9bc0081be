// Image I/O: conventions, layouts, round trips and face namings (lib/image/io.h, io_faces.h).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/point_sets.h"
#include "image/cube_geometry.h"
#include "image/io.h"
#include "image/io_faces.h"
#include "io_test_util.h"

namespace fs = std::filesystem;
using namespace sphc;
using namespace sphc::io_test;

TEST_CASE("layout names round trip and accept the short aliases", "[io]") {
  for (Layout l : {Layout::kAuto, Layout::kFaces, Layout::kHorizontalCross, Layout::kVerticalCross,
                   Layout::kHorizontalStrip, Layout::kVerticalStrip, Layout::kEquirect}) {
    REQUIRE(layout_from_string(to_string(l)) == l);
  }
  CHECK(layout_from_string("cross") == Layout::kHorizontalCross);
  CHECK(layout_from_string("strip") == Layout::kHorizontalStrip);
  CHECK_FALSE(layout_from_string("octahedral").has_value());
}

TEST_CASE("internal texels map to file texels one to one, centre to centre", "[io]") {
  for (int n : {1, 2, 3, 8, 17}) {
    const std::vector<uint32_t> map = internal_to_file_texels(n);
    std::set<uint32_t> seen(map.begin(), map.end());
    REQUIRE(seen.size() == map.size());
    REQUIRE(*seen.rbegin() == map.size() - 1);
    const size_t per_face = static_cast<size_t>(n) * n;
    for (size_t p = 0; p < map.size(); ++p) {
      const int face = static_cast<int>(p / per_face), j = static_cast<int>(p % per_face) / n, i = static_cast<int>(p % per_face) % n;
      const int g = static_cast<int>(map[p] / per_face), row = static_cast<int>(map[p] % per_face) / n,
                col = static_cast<int>(map[p] % per_face) % n;
      const Vec3 internal = cube_direction(face, (i + 0.5) / n, (j + 0.5) / n);
      const Vec3 file = file_face_direction(g, (col + 0.5) / n, (row + 0.5) / n);
      REQUIRE(length(internal - file) < 1e-12);
    }
  }
}

TEST_CASE("file faces follow the OpenGL table with file +Y as internal +Z", "[io]") {
  // Face centres: +X -X +Y -Y +Z -Z of the file are internal +x, -x, +z, -z, +y, -y.
  const Vec3 centres[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 0, -1}, {0, 1, 0}, {0, -1, 0}};
  for (int g = 0; g < 6; ++g) CHECK(length(file_face_direction(g, 0.5, 0.5) - centres[g]) < 1e-15);
  // +Z face (internal +y): s grows towards file +x (internal +x), t towards file -y (internal -z).
  const Vec3 right = file_face_direction(4, 1.0, 0.5), down = file_face_direction(4, 0.5, 1.0);
  CHECK(right.x > 0.7);
  CHECK(down.z < -0.7);
  // +X face: s grows towards file -z (internal -y); +Y face: t grows towards file +z (internal +y).
  CHECK(file_face_direction(0, 1.0, 0.5).y < -0.7);
  CHECK(file_face_direction(2, 0.5, 1.0).y > 0.7);
  // Row 0 of the side faces is the top (internal +z).
  for (int g : {0, 1, 4, 5}) CHECK(file_face_direction(g, 0.5, 0.0).z > 0.7);
}

TEST_CASE("face orientations: quarter turns and mirror act on the stored position", "[io]") {
  const int n = 4;
  int x, y;
  stored_position(n, {0, false}, 1, 0, &x, &y);
  CHECK((x == 1 && y == 0));
  stored_position(n, {1, false}, 3, 0, &x, &y);  // the top-right corner turns to the top-left
  CHECK((x == 0 && y == 0));
  stored_position(n, {2, true}, 1, 0, &x, &y);  // a vertical flip
  CHECK((x == 1 && y == 3));
  // Four quarter turns are the identity.
  for (int k = 0; k < 4; ++k) {
    int a = 2, b = 1;
    for (int t = 0; t < 4; ++t) stored_position(n, {1, false}, a, b, &a, &b);
    CHECK((a == 2 && b == 1));
  }
}

namespace {

constexpr Layout kAllLayouts[] = {Layout::kFaces, Layout::kHorizontalCross, Layout::kVerticalCross,
                                  Layout::kHorizontalStrip, Layout::kVerticalStrip, Layout::kEquirect};

std::string target_for(const fs::path& dir, Layout layout, const std::string& extension) {
  if (layout == Layout::kFaces) return (dir / "faces").string();
  return (dir / (std::string(to_string(layout)) + extension)).string();
}

}  // namespace

TEST_CASE("a smooth function in every layout reads back the same at every direction", "[io]") {
  const fs::path dir = scratch_folder("layouts");
  const int n = 24;
  const SphericalImage cube = smooth_cube(n);
  const std::vector<Vec3> directions = golden_ratio_points(2000);
  std::vector<LoadedImage> loaded;
  for (Layout layout : kAllLayouts) {
    const std::string path = target_for(dir, layout, ".exr");
    REQUIRE(write_spherical_image(cube, path, layout).ok());
    Result<LoadedImage> back = read_spherical_image(path);
    INFO(path << ": " << back.status().message());
    REQUIRE(back.ok());
    CHECK(back->source.layout == layout);
    CHECK(back->image.channels() == 3);
    if (layout != Layout::kEquirect) {
      // Float EXR keeps every texel exactly.
      REQUIRE(same_layout(back->image, cube));
      CHECK(back->image.data() == cube.data());
    } else {
      CHECK(back->image.geometry() == ImageGeometry::kEquirect);
      CHECK(back->image.width() == 4 * n);
      CHECK(back->image.height() == 2 * n);
    }
    loaded.push_back(std::move(*back));
  }
  // Every layout against the function and against the first layout, direction by direction.
  double worst_vs_function = 0, worst_vs_faces = 0;
  for (const Vec3& d : directions) {
    float expected[3], faces[3];
    smooth_function(d, expected);
    loaded[0].image.lookup(d, faces);
    for (const LoadedImage& l : loaded) {
      float v[3];
      l.image.lookup(d, v);
      for (int c = 0; c < 3; ++c) {
        worst_vs_function = std::max(worst_vs_function, double(std::abs(v[c] - expected[c])));
        worst_vs_faces = std::max(worst_vs_faces, double(std::abs(v[c] - faces[c])));
      }
    }
  }
  // Bilinear interpolation of a smooth function on 24^2 faces: well under 1% of its range; a
  // wrong face or orientation would be off by tenths.
  CHECK(worst_vs_function < 4e-3);
  CHECK(worst_vs_faces < 4e-3);
  fs::remove_all(dir);
}

TEST_CASE("an equirect image round trips exactly through EXR and its pixels keep their directions", "[io]") {
  const fs::path dir = scratch_folder("equirect");
  SphericalImage equirect = SphericalImage::equirect(32, 16, 3);
  equirect.fill(smooth_function);
  const std::string path = (dir / "map.exr").string();
  REQUIRE(write_spherical_image(equirect, path, Layout::kEquirect).ok());
  Result<LoadedImage> back = read_spherical_image(path);
  REQUIRE(back.ok());
  CHECK(back->source.layout == Layout::kEquirect);
  REQUIRE(same_layout(back->image, equirect));
  CHECK(back->image.data() == equirect.data());
  // Row 0 is the top (internal +z) and the centre column looks along +x.
  CHECK(back->image.pixel_direction(back->image.index(0, 16, 0)).z > 0.99);
  CHECK(back->image.pixel_direction(back->image.index(0, 16, 8)).x > 0.98);
  fs::remove_all(dir);
}

TEST_CASE("8-bit files store values clamped and rounded, read back scaled to 0..1", "[io]") {
  const fs::path dir = scratch_folder("ldr");
  SphericalImage cube = smooth_cube(8);
  cube.pixel(0)[0] = 1.7f;   // clamps to 1
  cube.pixel(1)[0] = -0.3f;  // clamps to 0
  for (const char* extension : {".png", ".jpg"}) {
    const std::string path = (dir / (std::string("cross") + extension)).string();
    REQUIRE(write_spherical_image(cube, path, Layout::kHorizontalCross).ok());
    Result<LoadedImage> back = read_spherical_image(path);
    REQUIRE(back.ok());
    REQUIRE(same_layout(back->image, cube));
    double worst = 0, mean = 0;
    for (size_t k = 0; k < cube.data().size(); ++k) {
      const double stored = std::round(std::clamp(cube.data()[k], 0.0f, 1.0f) * 255.0) / 255.0;
      worst = std::max(worst, std::abs(stored - back->image.data()[k]));
      mean += std::abs(stored - back->image.data()[k]) / cube.data().size();
    }
    if (std::string(extension) == ".png") {
      CHECK(worst < 1e-6);  // lossless: exactly the rounded 8-bit value
    } else {
      CHECK(mean < 0.02);  // lossy (ringing next to the clamped texels), but the layout is right
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("one channel is kept as one channel", "[io]") {
  const fs::path dir = scratch_folder("mono");
  SphericalImage cube = SphericalImage::cube(6, 1);
  cube.fill([](const Vec3& d, float* out) { out[0] = static_cast<float>(d.z * 3.0 - 1.0); });  // negatives kept
  REQUIRE(write_spherical_image(cube, (dir / "faces").string(), Layout::kFaces).ok());
  Result<LoadedImage> back = read_spherical_image((dir / "faces").string());
  REQUIRE(back.ok());
  CHECK(back->image.channels() == 1);
  CHECK(back->source.file_channels == 1);
  CHECK(back->image.data() == cube.data());
  fs::remove_all(dir);
}

TEST_CASE("every face naming is detected from the folder and from one face file, with its prefix", "[io]") {
  const fs::path dir = scratch_folder("namings");
  const SphericalImage cube = smooth_cube(6);
  for (const FaceNaming& naming : face_namings()) {
    ImageSource like;
    like.layout = Layout::kFaces;
    like.naming = std::string(naming.name);
    like.prefix = "sky01_";
    like.extension = ".exr";
    const fs::path folder = dir / std::string(naming.name);
    REQUIRE(write_spherical_image(cube, folder.string(), Layout::kFaces, &like).ok());
    for (int g = 0; g < 6; ++g) {
      REQUIRE(fs::exists(folder / ("sky01_" + std::string(naming.tokens[g]) + ".exr")));
    }
    for (const fs::path& path : {folder, folder / ("sky01_" + std::string(naming.tokens[3]) + ".exr")}) {
      Result<LoadedImage> back = read_spherical_image(path.string());
      INFO(path << ": " << back.status().message());
      REQUIRE(back.ok());
      CHECK(back->source.layout == Layout::kFaces);
      CHECK(back->source.naming == naming.name);
      CHECK(back->source.prefix == "sky01_");
      CHECK(back->source.extension == ".exr");
      REQUIRE(back->source.face_files.size() == 6);
      CHECK(fs::path(back->source.face_files[0]).filename() == "sky01_" + std::string(naming.tokens[0]) + ".exr");
      // The naming's orientation is undone on reading: the same cube comes back.
      CHECK(back->image.data() == cube.data());
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("faces are written with the naming of the source they imitate, px.exr by default", "[io]") {
  const fs::path dir = scratch_folder("like");
  const SphericalImage cube = smooth_cube(4);
  REQUIRE(write_spherical_image(cube, (dir / "default").string(), Layout::kFaces).ok());
  for (const char* name : {"px.exr", "nx.exr", "py.exr", "ny.exr", "pz.exr", "nz.exr"}) {
    CHECK(fs::exists(dir / "default" / name));
  }
  Result<LoadedImage> source = read_spherical_image((dir / "default").string());
  REQUIRE(source.ok());
  // Imitating a Quake-named PNG set: names, prefix and extension follow it.
  ImageSource like = source->source;
  like.naming = "quake";
  like.prefix = "city_";
  like.extension = ".png";
  REQUIRE(write_spherical_image(cube, (dir / "quake").string(), Layout::kAuto, &like).ok());
  CHECK(fs::exists(dir / "quake" / "city_bk.png"));
  CHECK(fs::exists(dir / "quake" / "city_up.png"));
  // No temporary file is left behind.
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir / "quake")) files += e.is_regular_file();
  CHECK(files == 6);
  fs::remove_all(dir);
}

TEST_CASE("a DDS cube map is read as OpenImageIO exposes it: a 1:6 strip +x -x +y -y +z -z", "[io]") {
  // An uncompressed 8-bit RGBA DDS cube map made by hand (OpenImageIO 2.4 cannot write DDS).
  const int n = 4;
  std::vector<uint8_t> bytes(128, 0);
  auto put32 = [&](size_t offset, uint32_t v) {
    for (int b = 0; b < 4; ++b) bytes[offset + b] = static_cast<uint8_t>(v >> (8 * b));
  };
  bytes[0] = 'D', bytes[1] = 'D', bytes[2] = 'S', bytes[3] = ' ';
  put32(4, 124);                               // header size
  put32(8, 0x1 | 0x2 | 0x4 | 0x8 | 0x1000);    // caps, height, width, pitch, pixel format
  put32(12, n), put32(16, n), put32(20, n * 4);
  put32(76, 32), put32(80, 0x41), put32(88, 32);  // pixel format: RGB + alpha, 32 bits
  put32(92, 0xff), put32(96, 0xff00), put32(100, 0xff0000), put32(104, 0xff000000);
  put32(108, 0x1000 | 0x8), put32(112, 0x200 | 0xFC00);  // a complete cube map
  for (int g = 0; g < 6; ++g) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        bytes.insert(bytes.end(), {uint8_t(40 * g), uint8_t(60 * x), uint8_t(60 * y), uint8_t(255)});
      }
    }
  }
  const fs::path dir = scratch_folder("dds");
  const std::string path = (dir / "cube.dds").string();
  REQUIRE(write_file_atomic(path, bytes).ok());
  Result<LoadedImage> back = read_spherical_image(path);
  INFO(back.status().message());
  REQUIRE(back.ok());
  CHECK(back->source.layout == Layout::kVerticalStrip);
  REQUIRE(back->image.width() == n);
  CHECK(back->image.channels() == 3);  // alpha dropped
  // Each internal texel holds the file texel the convention maps it to.
  const std::vector<uint32_t> map = internal_to_file_texels(n);
  for (size_t p = 0; p < map.size(); ++p) {
    const int g = static_cast<int>(map[p] / (n * n)), row = static_cast<int>(map[p] % (n * n)) / n,
              col = static_cast<int>(map[p] % (n * n)) % n;
    CHECK(back->image.pixel(p)[0] == Approx(40 * g / 255.0));
    CHECK(back->image.pixel(p)[1] == Approx(60 * col / 255.0));
    CHECK(back->image.pixel(p)[2] == Approx(60 * row / 255.0));
  }
  fs::remove_all(dir);
}

TEST_CASE("seam mismatch is zero for a constant cube and small for a smooth one", "[io]") {
  SphericalImage constant = SphericalImage::cube(8, 1);
  std::fill(constant.data().begin(), constant.data().end(), 2.5f);
  CHECK(cube_seam_mismatch(constant) == 0.0);
  const SphericalImage cube = smooth_cube(32);
  // Across an edge, texels are as close as neighbours inside a face.
  CHECK(cube_seam_mismatch(cube) < 1.5 * cube_interior_mismatch(cube));
  // A face put in upside down breaks its four seams.
  SphericalImage broken = cube;
  const int n = 32;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) broken.pixel(broken.index(5, i, j))[c] = cube.pixel(cube.index(5, i, n - 1 - j))[c];
    }
  }
  CHECK(cube_seam_mismatch(broken) > 5 * cube_seam_mismatch(cube));
}
