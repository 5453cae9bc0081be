// Reading and writing spherical images.
//
// Files: EXR (recognized by its magic number when reading, by ".exr" when writing) is read and
// written in-process through OpenEXR (image/exr_file.h; ZIP scanlines, the common HDR file,
// inflated with libdeflate in parallel). Every other format (PNG, JPEG, HDR, TIFF, DDS, ...) goes
// through OpenImageIO in a separate module, libsphc_oiio.so, dlopen()ed on first use
// (image/oiio_module.h says where it is looked for; SPHC_OIIO_MODULE overrides): sphc itself
// links no OpenImageIO, so a process that only touches EXR starts without its ~260 libraries.
// Both backends sit behind one reader (image/raster_file.h: header, then float pixels of chosen
// channels), so the layouts below are one code path; EXR reads give exactly the pixels
// OpenImageIO gives (tests/image/test_io_backends.cpp). Without the module, non-EXR files are an
// error naming the file and the module.
//
// Layouts (detected from the file count and aspect ratio unless given):
//   faces     a folder (or any one face file) of six files named by a known convention:
//             px/nx/py/ny/pz/nz, posx/negx/..., positive_x/..., right/left/top/bottom/front/back,
//             Quake's rt/lf/up/dn/ft/bk, px/mx/py/my/pz/mz; optional prefix ("sky_px.exr")
//   hcross    4:3 horizontal cross      vcross   3:4 vertical cross
//   hstrip    6:1 horizontal strip      vstrip   1:6 vertical strip (order +x -x +y -y +z -z)
//   equirect  2:1 latitude-longitude map
// Face files follow the OpenGL cube-map convention (y up, left-handed view from inside); every
// layout's orientation against the internal z-up frame is documented in docs/layouts.md.
//
// Values: float and half files are read as stored (linear). 8- and 16-bit files (and EXR's
// 32-bit uint channels) are read as stored and scaled to [0, 1]: no sRGB decoding (the survey's
// LDR error is on stored values). EXR: part 0, its data window (the display window is ignored).
// Alpha is dropped; 1 and 3 channels are kept; 2 channels keep the first.
// Negative texels are kept (the real HDR maps have some). NaN/Inf texels are an error naming
// the file and the first bad pixel, unless NonFinite::kReplace: NaN -> 0, +-Inf -> the largest
// finite magnitude of that channel with the same sign.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"
#include "image/spherical_image.h"

namespace sphc {

enum class Layout { kAuto, kFaces, kHorizontalCross, kVerticalCross, kHorizontalStrip, kVerticalStrip, kEquirect };

std::string_view to_string(Layout layout);  // "auto", "faces", "hcross", "vcross", "hstrip", "vstrip", "equirect"
// Also accepts "cross" (= hcross) and "strip" (= hstrip).
std::optional<Layout> layout_from_string(std::string_view s);

enum class NonFinite { kError, kReplace };

struct ReadOptions {
  Layout layout = Layout::kAuto;
  NonFinite non_finite = NonFinite::kError;
  // Refuse inputs with more pixels than this (all faces together), before reading them.
  size_t max_pixels = size_t{1} << 27;  // 134 M texels, 1.6 GB as RGB floats
};

// Where an image came from, so that `decode --like` can write the same layout and naming.
struct ImageSource {
  std::string path;                     // the file or folder given
  Layout layout = Layout::kAuto;        // resolved layout
  std::vector<std::string> face_files;  // faces: the six files in internal order of the naming
  std::string naming;                   // faces: the convention's name, e.g. "px", "posx", "quake"
  std::string prefix, extension;        // faces: "sky_" and ".exr" for sky_px.exr
  int file_width = 0, file_height = 0;  // the (first) file's size
  int file_channels = 0;
};

struct LoadedImage {
  SphericalImage image;
  ImageSource source;
};

// `path` is a file or a folder of six faces. Errors name the file and the problem.
Result<LoadedImage> read_spherical_image(const std::string& path, const ReadOptions& options = {});

// Writes `image` (a cube image for every layout but equirect, which takes either geometry and
// resamples a cube) to `path` in `layout`. Faces: `path` is a folder (created if needed) and
// the files are named as `like` was (or "px.exr" ... by default). The extension of `path`
// (or of `like`) chooses the file format. Every file is written to a temporary name in the
// same folder and renamed, so a failed write leaves any existing output intact.
Status write_spherical_image(const SphericalImage& image, const std::string& path, Layout layout,
                             const ImageSource* like = nullptr);

// Writes bytes to `path` through a temporary file and a rename.
Status write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes);
Result<std::vector<uint8_t>> read_file(const std::string& path, size_t max_bytes = size_t{1} << 30);

}  // namespace sphc
