// Helpers shared by the image I/O tests: scratch folders and a smooth test function.
#pragma once

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/vec3.h"
#include "image/spherical_image.h"

namespace sphc::io_test {

// A fresh, empty folder under the system temp folder, unique to this process and `name`.
inline std::filesystem::path scratch_folder(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sphc_io_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A smooth, non-symmetric function of the direction, positive, in [0, 1] (so 8-bit can store it).
inline void smooth_function(const Vec3& d, float* out) {
  out[0] = static_cast<float>(0.5 + 0.3 * d.x + 0.1 * d.y * d.z);
  out[1] = static_cast<float>(0.5 + 0.25 * d.y - 0.15 * d.x * d.x);
  out[2] = static_cast<float>(0.45 + 0.35 * d.z + 0.1 * d.x * d.y);
}

inline SphericalImage smooth_cube(int n) {
  SphericalImage cube = SphericalImage::cube(n, 3);
  cube.fill(smooth_function);
  return cube;
}

inline std::string data_dir() { return std::string(SPHC_SOURCE_DIR) + "/../shared/data"; }

}  // namespace sphc::io_test
