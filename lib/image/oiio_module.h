// The OpenImageIO module (lib/oiio_module/sphc_oiio.h) as the raster_file.h backend for every
// format but EXR. The module is dlopen()ed on first use and stays loaded. It is looked for at
//   $SPHC_OIIO_MODULE (when set, the only place tried),
//   libsphc_oiio.so next to the executable, then ../lib/sphc/libsphc_oiio.so from it,
//   the build tree's module (its path is compiled in),
// and when none loads, reading or writing such a file is an error naming the file, the places
// tried and why each failed.
#pragma once

#include <memory>
#include <string>

#include "core/status.h"
#include "image/raster_file.h"

namespace sphc {

Result<std::unique_ptr<RasterInput>> open_with_oiio_module(const std::string& path);
// The file the module was loaded from (loading it if not yet), or why none loads.
Result<std::string> oiio_module_path();
// Errors do not name `path` (raster_file.h, write_raster).
Status write_with_oiio_module(const std::string& path, int width, int height, int channels, SampleType type,
                              const void* pixels);

}  // namespace sphc
