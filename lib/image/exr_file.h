// EXR files read and written in-process through OpenEXR (the raster_file.h backend for EXR).
// Reading presents what OpenImageIO presents, so that both backends give the same pixels:
// part 0, its data window (the display window is ignored), channels in OpenImageIO's order
// (by layer, then R G B Y ... A ... Z, then by name), half and float as stored, uint scaled by
// 1 / (2^32 - 1). Subsampled and deep images are refused.
#pragma once

#include <memory>
#include <string>

#include "core/status.h"
#include "image/raster_file.h"

namespace sphc {

// True when the file starts with the EXR magic number.
bool is_exr_file(const std::string& path);

Result<std::unique_ptr<RasterInput>> open_exr(const std::string& path);

// Float samples, ZIP compression, scanlines, channels R G B (A) or Y; no time stamp, so the
// same pixels always give the same bytes.
Status write_exr(const std::string& path, int width, int height, int channels, const float* pixels);

}  // namespace sphc
