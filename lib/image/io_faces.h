// Internals of the image I/O (io.h) shared with its tests: the file-side cube convention,
// the face namings with their measured orientations, the layouts as six face regions, and
// the seam mismatch used to verify conventions on real data (docs/layouts.md).
//
// File-side cube (OpenGL cube-map convention, y up, left-handed): faces in the order
//   +X, -X, +Y, -Y, +Z, -Z  (index g = 0..5), each an n x n image, column s, row t (row 0 = t = 0):
//   +X: s = -z, t = -y    -X: s = +z, t = -y    +Y: s = +x, t = +z
//   -Y: s = +x, t = -z    +Z: s = +x, t = -y    -Z: s = -x, t = -y
// (s, t in [-1, 1] on the face plane before the /2 + 1/2). A file direction (x_f, y_f, z_f) is the
// internal direction (x_f, z_f, y_f): the file's up +Y is the internal +Z; the swap of two axes is
// a reflection, which turns the left-handed file frame into the right-handed internal one.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"
#include "core/vec3.h"
#include "image/io.h"
#include "image/spherical_image.h"

namespace sphc {

inline constexpr int kCubeFaces = 6;

// The internal unit direction through (s, t) in [0, 1]^2 of file face g.
Vec3 file_face_direction(int g, double s, double t);

// For an n x n cube, the file texel (g * n * n + row * n + col) of every internal texel
// (face * n * n + j * n + i). Centres map to centres, so this is a bijection.
std::vector<uint32_t> internal_to_file_texels(int n);

// How a stored face image sits against its file face: the stored image is the file face image
// rotated by quarter_turns * 90 degrees counter-clockwise (as displayed, row 0 on top), then
// mirrored left-right when `mirrored`.
struct FaceOrientation {
  int quarter_turns = 0;
  bool mirrored = false;
};
// The stored pixel (x, y) that holds file-face pixel (col, row) of an n x n face.
void stored_position(int n, FaceOrientation o, int col, int row, int* x, int* y);

// A face naming: the file-name token of each file face g and the orientation of its image.
struct FaceNaming {
  std::string_view name;                   // "px", "posx", "positive", "words", "quake", "pxmx"
  std::array<std::string_view, 6> tokens;  // file face order +X -X +Y -Y +Z -Z
  std::array<FaceOrientation, 6> orientation;
};
std::span<const FaceNaming> face_namings();
const FaceNaming* find_face_naming(std::string_view name);

// Six face files found by name: files[g] is file face g's file.
struct FaceSet {
  const FaceNaming* naming = nullptr;
  std::string folder, prefix, extension;  // "sky_" and ".png" for sky_px.png
  std::array<std::string, 6> files;
};
// The one complete face set in `folder`; errors name missing faces or conflicting sets.
Result<FaceSet> find_face_set_in_folder(const std::string& folder);
// The complete face set that the face file `file` belongs to.
Result<FaceSet> find_face_set_of_file(const std::string& file);
// True when the file's name ends in a face token of some naming (before the extension).
bool has_face_file_name(const std::string& file);
// The file name of face g in `naming` with prefix and extension.
std::string face_file_name(const FaceNaming& naming, int g, const std::string& prefix, const std::string& extension);

// An image as stored in a file: row-major, channel-interleaved floats.
struct RawImage {
  std::string path;
  int width = 0, height = 0, channels = 0;
  std::vector<float> data;
  const float* pixel(int x, int y) const {
    return data.data() + (static_cast<size_t>(y) * width + x) * channels;
  }
  float* pixel(int x, int y) { return data.data() + (static_cast<size_t>(y) * width + x) * channels; }
};

// Where file face g lives in a stored image: the n x n block at (x0, y0) of images[image].
struct FaceRegion {
  int image = 0;
  int x0 = 0, y0 = 0;
  FaceOrientation orientation;
};
using FaceRegions = std::array<FaceRegion, 6>;

// The single-image cube layouts (hcross, vcross, hstrip, vstrip) as regions of one image with
// face size n, and that image's size.
struct CubeLayoutGeometry {
  FaceRegions regions;
  int width = 0, height = 0;
};
CubeLayoutGeometry single_image_cube_layout(Layout layout, int n);

// Builds the internal cube from six file-face regions (all images have `channels` channels).
SphericalImage cube_from_regions(std::span<const RawImage> images, const FaceRegions& regions, int n,
                                 int channels);
// The inverse: writes the cube's texels into the regions of `images` (already sized).
void cube_to_regions(const SphericalImage& cube, const FaceRegions& regions, std::span<RawImage> images);

// Mean absolute difference (over channels) between the texels on both sides of the 12 cube
// edges: small when the faces are put together right. And the same mean over horizontally and
// vertically adjacent texels inside the faces, the scale a right seam should match.
double cube_seam_mismatch(const SphericalImage& cube);
double cube_interior_mismatch(const SphericalImage& cube);

}  // namespace sphc
