// One image file as the layout code sees it, whichever library reads or writes it: a header
// checked before any pixel is read, then float pixels of chosen channels. EXR files are read
// and written in-process through OpenEXR (exr_file.cpp); every other format goes through the
// OpenImageIO module, loaded on first use (oiio_module.cpp). Which one handles a file is decided
// here: by the EXR magic number when reading, by the .exr extension when writing.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "core/status.h"

namespace sphc {

struct RasterHeader {
  int width = 0, height = 0, depth = 1, channels = 0;
  int alpha_channel = -1;      // -1 when none
  bool dds_cube = false;       // a DDS cube map, which OpenImageIO exposes as a 1:6 strip
  std::string dds_cube_sides;  // its sides, "+x -x +y -y +z -z" when complete
};

class RasterInput {
 public:
  virtual ~RasterInput() = default;
  const RasterHeader& header() const { return header_; }
  // Reads the whole image: the file channels listed in `channels`, interleaved in that order,
  // into `out` (width * height * channels.size() floats). Integer samples are scaled to [0, 1].
  virtual Status read(std::span<const int> channels, float* out) = 0;

 protected:
  RasterHeader header_;
};

// Opens `path` (which exists and is a regular file) and reads its header.
Result<std::unique_ptr<RasterInput>> open_raster(const std::string& path);

enum class SampleType { kFloat, kUint8 };

// Writes `pixels` (width * height * channels interleaved samples of `type`) to `path`, in the
// format its extension names; one channel is named "Y". The errors do not name `path`: the
// caller writes to a temporary file and names its destination.
Status write_raster(const std::string& path, int width, int height, int channels, SampleType type,
                    const void* pixels);

}  // namespace sphc
