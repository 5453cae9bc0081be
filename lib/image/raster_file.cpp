// Which backend reads or writes a file (raster_file.h).
#include "image/raster_file.h"

#include <cctype>
#include <filesystem>

#include "image/exr_file.h"
#include "image/oiio_module.h"

namespace sphc {

Result<std::unique_ptr<RasterInput>> open_raster(const std::string& path) {
  if (is_exr_file(path)) return open_exr(path);
  return open_with_oiio_module(path);
}

Status write_raster(const std::string& path, int width, int height, int channels, SampleType type,
                    const void* pixels) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".exr" && type == SampleType::kFloat) {
    return write_exr(path, width, height, channels, static_cast<const float*>(pixels));
  }
  return write_with_oiio_module(path, width, height, channels, type, pixels);
}

}  // namespace sphc
