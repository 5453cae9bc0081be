#include "image/io_faces.h"

#include <algorithm>
#include <cmath>

#include "image/cube_geometry.h"

namespace sphc {

namespace {

// A file-frame direction (x_f, y_f, z_f) is the internal (x_f, z_f, y_f) and back (an involution).
Vec3 swap_yz(const Vec3& d) { return Vec3(d.x, d.z, d.y); }

struct FileFaceCoord {
  int face;
  double s, t;  // [0, 1]
};

// The OpenGL cube-map face selection and (s, t) of a file-frame direction (GL spec, Table 8.19).
FileFaceCoord file_face_coord_of_file_direction(const Vec3& r) {
  const double ax = std::abs(r.x), ay = std::abs(r.y), az = std::abs(r.z);
  FileFaceCoord c{};
  double sc, tc, ma;
  if (ax >= ay && ax >= az) {
    ma = ax;
    c.face = r.x > 0 ? 0 : 1;
    sc = r.x > 0 ? -r.z : r.z;
    tc = -r.y;
  } else if (ay >= az) {
    ma = ay;
    c.face = r.y > 0 ? 2 : 3;
    sc = r.x;
    tc = r.y > 0 ? r.z : -r.z;
  } else {
    ma = az;
    c.face = r.z > 0 ? 4 : 5;
    sc = r.z > 0 ? r.x : -r.x;
    tc = -r.y;
  }
  c.s = std::clamp(0.5 * (sc / ma + 1.0), 0.0, 1.0);
  c.t = std::clamp(0.5 * (tc / ma + 1.0), 0.0, 1.0);
  return c;
}

constexpr FaceOrientation kUpright{0, false};
constexpr FaceOrientation kUpsideDown{2, true};  // turned by 180 degrees and mirrored: flipped vertically
constexpr std::array<FaceOrientation, 6> kAllUpright{kUpright, kUpright, kUpright, kUpright, kUpright, kUpright};

// The namings' face assignments and orientations were measured by seam mismatch on the real
// data sets (docs/layouts.md has the figures); namings without a real data set take the plain
// OpenGL assignment in the order their names are usually listed in.
constexpr FaceNaming kNamings[] = {
    // open3d and the NDFs: the OpenGL convention as it is.
    {"px", {"px", "nx", "py", "ny", "pz", "nz"}, kAllUpright},
    {"posx", {"posx", "negx", "posy", "negy", "posz", "negz"}, kAllUpright},
    {"positive", {"positive_x", "negative_x", "positive_y", "negative_y", "positive_z", "negative_z"}, kAllUpright},
    {"words", {"right", "left", "top", "bottom", "front", "back"}, kAllUpright},
    // Red Eclipse (Quake names): front on +X, no face turned. Seams fix the assignment up to a
    // turn about the up axis; this one of the four needs no turned face.
    {"quake", {"ft", "bk", "up", "dn", "rt", "lf"}, kAllUpright},
    // Cesium: named by the OpenGL axes, every image flipped vertically (Cesium uploads with flipY).
    {"pxmx", {"px", "mx", "py", "my", "pz", "mz"}, {kUpsideDown, kUpsideDown, kUpsideDown, kUpsideDown, kUpsideDown, kUpsideDown}},
};

}  // namespace

Vec3 file_face_direction(int g, double s, double t) {
  const double sc = 2.0 * s - 1.0, tc = 2.0 * t - 1.0;
  Vec3 r;
  switch (g) {
    case 0: r = Vec3(1.0, -tc, -sc); break;
    case 1: r = Vec3(-1.0, -tc, sc); break;
    case 2: r = Vec3(sc, 1.0, tc); break;
    case 3: r = Vec3(sc, -1.0, -tc); break;
    case 4: r = Vec3(sc, -tc, 1.0); break;
    default: r = Vec3(-sc, -tc, -1.0); break;
  }
  return normalize(swap_yz(r));
}

std::vector<uint32_t> internal_to_file_texels(int n) {
  const size_t per_face = static_cast<size_t>(n) * n;
  std::vector<uint32_t> map(kCubeFaces * per_face);
  for (int f = 0; f < kCubeFaces; ++f) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Vec3 d = cube_direction(f, (i + 0.5) / n, (j + 0.5) / n);
        const FileFaceCoord c = file_face_coord_of_file_direction(swap_yz(d));
        // Texel centres land on texel centres (both grids are the same cube's): the floor is
        // half a texel away from any rounding trouble.
        const int col = std::min(n - 1, static_cast<int>(c.s * n));
        const int row = std::min(n - 1, static_cast<int>(c.t * n));
        map[f * per_face + static_cast<size_t>(j) * n + i] =
            static_cast<uint32_t>(c.face * per_face + static_cast<size_t>(row) * n + col);
      }
    }
  }
  return map;
}

void stored_position(int n, FaceOrientation o, int col, int row, int* x, int* y) {
  int a = col, b = row;
  for (int k = 0; k < (o.quarter_turns & 3); ++k) {
    // A counter-clockwise quarter turn moves pixel (a, b) to (b, n - 1 - a).
    const int na = b, nb = n - 1 - a;
    a = na;
    b = nb;
  }
  if (o.mirrored) a = n - 1 - a;
  *x = a;
  *y = b;
}

std::span<const FaceNaming> face_namings() { return kNamings; }

const FaceNaming* find_face_naming(std::string_view name) {
  for (const FaceNaming& naming : kNamings) {
    if (naming.name == name) return &naming;
  }
  return nullptr;
}

CubeLayoutGeometry single_image_cube_layout(Layout layout, int n) {
  CubeLayoutGeometry g;
  auto at = [&](int face, int bx, int by, int quarter_turns = 0) {
    g.regions[face] = FaceRegion{0, bx * n, by * n, FaceOrientation{quarter_turns, false}};
  };
  switch (layout) {
    case Layout::kHorizontalCross:
      //     +Y
      //  -X +Z +X -Z
      //     -Y
      g.width = 4 * n;
      g.height = 3 * n;
      at(2, 1, 0), at(1, 0, 1), at(4, 1, 1), at(0, 2, 1), at(5, 3, 1), at(3, 1, 2);
      break;
    case Layout::kVerticalCross:
      //     +Y
      //  -X +Z +X
      //     -Y
      //     -Z   (turned by 180 degrees so that its edge with -Y touches -Y)
      g.width = 3 * n;
      g.height = 4 * n;
      at(2, 1, 0), at(1, 0, 1), at(4, 1, 1), at(0, 2, 1), at(3, 1, 2), at(5, 1, 3, 2);
      break;
    case Layout::kHorizontalStrip:
      g.width = 6 * n;
      g.height = n;
      for (int f = 0; f < kCubeFaces; ++f) at(f, f, 0);
      break;
    default:  // vertical strip
      g.width = n;
      g.height = 6 * n;
      for (int f = 0; f < kCubeFaces; ++f) at(f, 0, f);
      break;
  }
  return g;
}

SphericalImage cube_from_regions(std::span<const RawImage> images, const FaceRegions& regions, int n,
                                 int channels) {
  SphericalImage cube = SphericalImage::cube(n, channels);
  const std::vector<uint32_t> map = internal_to_file_texels(n);
  const size_t per_face = static_cast<size_t>(n) * n;
  for (size_t p = 0; p < map.size(); ++p) {
    const int g = static_cast<int>(map[p] / per_face);
    const int row = static_cast<int>(map[p] % per_face) / n, col = static_cast<int>(map[p] % per_face) % n;
    const FaceRegion& r = regions[g];
    int x, y;
    stored_position(n, r.orientation, col, row, &x, &y);
    const float* src = images[r.image].pixel(r.x0 + x, r.y0 + y);
    std::copy(src, src + channels, cube.pixel(p));
  }
  return cube;
}

void cube_to_regions(const SphericalImage& cube, const FaceRegions& regions, std::span<RawImage> images) {
  const int n = cube.width(), channels = cube.channels();
  const std::vector<uint32_t> map = internal_to_file_texels(n);
  const size_t per_face = static_cast<size_t>(n) * n;
  for (size_t p = 0; p < map.size(); ++p) {
    const int g = static_cast<int>(map[p] / per_face);
    const int row = static_cast<int>(map[p] % per_face) / n, col = static_cast<int>(map[p] % per_face) % n;
    const FaceRegion& r = regions[g];
    int x, y;
    stored_position(n, r.orientation, col, row, &x, &y);
    const float* src = cube.pixel(p);
    std::copy(src, src + channels, images[r.image].pixel(r.x0 + x, r.y0 + y));
  }
}

namespace {
double texel_difference(const SphericalImage& cube, size_t a, size_t b) {
  double sum = 0;
  for (int ch = 0; ch < cube.channels(); ++ch) sum += std::abs(double(cube.pixel(a)[ch]) - cube.pixel(b)[ch]);
  return sum / cube.channels();
}
}  // namespace

double cube_seam_mismatch(const SphericalImage& cube) {
  const int n = cube.width();
  double sum = 0;
  size_t count = 0;
  auto across = [&](int f, int i, int j, int oi, int oj) {
    const CubeTexel t = cube_wrap_texel(n, f, oi, oj);
    sum += texel_difference(cube, cube.index(f, i, j), cube.index(t.face, t.i, t.j));
    ++count;
  };
  for (int f = 0; f < kCubeFaces; ++f) {
    for (int k = 0; k < n; ++k) {
      across(f, 0, k, -1, k);
      across(f, n - 1, k, n, k);
      across(f, k, 0, k, -1);
      across(f, k, n - 1, k, n);
    }
  }
  return count ? sum / count : 0.0;
}

double cube_interior_mismatch(const SphericalImage& cube) {
  const int n = cube.width();
  double sum = 0;
  size_t count = 0;
  for (int f = 0; f < kCubeFaces; ++f) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        if (i + 1 < n) sum += texel_difference(cube, cube.index(f, i, j), cube.index(f, i + 1, j)), ++count;
        if (j + 1 < n) sum += texel_difference(cube, cube.index(f, i, j), cube.index(f, i, j + 1)), ++count;
      }
    }
  }
  return count ? sum / count : 0.0;
}

}  // namespace sphc
