// Writing spherical images and files, always through a temporary file in the destination's
// folder and a rename, so that a failed write leaves any existing output intact.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "image/io.h"
#include "image/io_faces.h"
#include "image/raster_file.h"

namespace sphc {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Float formats keep every value; 8-bit formats clamp to [0, 1] and round.
std::optional<SampleType> sample_type_of(const std::string& extension) {
  const std::string e = lower(extension);
  if (e == ".exr" || e == ".hdr" || e == ".pfm" || e == ".tif" || e == ".tiff") return SampleType::kFloat;
  if (e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".webp" || e == ".tga" || e == ".bmp") return SampleType::kUint8;
  return std::nullopt;
}

// A name in the same folder (so the rename stays on one file system) that no other writer of
// this process or another uses; it keeps the extension, which selects the format.
fs::path temporary_path(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  std::string name = ".";
  name += target.stem().string();
  name += ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  name += target.extension().string();
  return target.parent_path() / name;
}

Status check_destination(const fs::path& target) {
  std::error_code ec;
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, ec)) return Status::Io(target.string() + ": the folder " + folder.string() + " does not exist");
  if (fs::exists(target, ec) && !fs::is_regular_file(target, ec)) {
    return Status::Io(target.string() + ": exists and is not a regular file");
  }
  return Status::Ok();
}

Status commit(const fs::path& temporary, const fs::path& target) {
  std::error_code ec;
  fs::rename(temporary, target, ec);
  if (ec) {
    fs::remove(temporary, ec);
    return Status::Io(target.string() + ": cannot rename the temporary file into place: " + ec.message());
  }
  return Status::Ok();
}

// Writes `raw` to a temporary file next to `target`; returns its path.
Result<fs::path> write_raw_temporary(const RawImage& raw, const fs::path& target) {
  const std::string extension = target.extension().string();
  const std::optional<SampleType> type = sample_type_of(extension);
  if (!type) {
    return Status::Invalid(target.string() + ": unknown image extension \"" + extension +
                           "\" (exr, hdr, pfm, tif: float; png, jpg, webp, tga, bmp: 8-bit)");
  }
  SPHC_RETURN_IF_ERROR(check_destination(target));
  const fs::path temporary = temporary_path(target);
  std::vector<uint8_t> bytes;
  const void* pixels = raw.data.data();
  if (*type == SampleType::kUint8) {
    bytes.resize(raw.data.size());
    for (size_t k = 0; k < raw.data.size(); ++k) {
      const float v = std::isnan(raw.data[k]) ? 0.0f : std::clamp(raw.data[k], 0.0f, 1.0f);
      bytes[k] = static_cast<uint8_t>(std::lround(v * 255.0f));
    }
    pixels = bytes.data();
  }
  const Status written = write_raster(temporary.string(), raw.width, raw.height, raw.channels, *type, pixels);
  if (!written) {
    std::error_code ec;
    fs::remove(temporary, ec);
    return written.WithContext(target.string());
  }
  return temporary;
}

Status write_raw(const RawImage& raw, const fs::path& target) {
  Result<fs::path> temporary = write_raw_temporary(raw, target);
  if (!temporary) return temporary.status();
  return commit(*temporary, target);
}

RawImage blank(int width, int height, int channels) {
  RawImage raw;
  raw.width = width;
  raw.height = height;
  raw.channels = channels;
  raw.data.assign(static_cast<size_t>(width) * height * channels, 0.0f);
  return raw;
}

Status write_faces(const SphericalImage& image, const std::string& path, const ImageSource* like) {
  const FaceNaming* naming = find_face_naming("px");
  std::string prefix, extension = ".exr";
  if (like && like->layout == Layout::kFaces) {
    naming = find_face_naming(like->naming);
    if (!naming) return Status::Invalid(path + ": unknown face naming \"" + like->naming + "\" in the source to imitate");
    prefix = like->prefix;
    extension = like->extension;
  }
  std::error_code ec;
  fs::create_directories(path, ec);
  if (!fs::is_directory(path, ec)) return Status::Io(path + ": cannot create the folder for the faces");
  const int n = image.width();
  std::vector<RawImage> faces(kCubeFaces, blank(n, n, image.channels()));
  FaceRegions regions;
  for (int g = 0; g < kCubeFaces; ++g) regions[g] = FaceRegion{g, 0, 0, naming->orientation[g]};
  cube_to_regions(image, regions, faces);
  // All six are written before any is renamed, so a failure in writing leaves the old set whole.
  std::vector<std::pair<fs::path, fs::path>> written;
  for (int g = 0; g < kCubeFaces; ++g) {
    const fs::path target = fs::path(path) / face_file_name(*naming, g, prefix, extension);
    Result<fs::path> temporary = write_raw_temporary(faces[g], target);
    if (!temporary) {
      for (const auto& w : written) fs::remove(w.first, ec);
      return temporary.status();
    }
    written.emplace_back(*temporary, target);
  }
  for (const auto& [temporary, target] : written) SPHC_RETURN_IF_ERROR(commit(temporary, target));
  return Status::Ok();
}

}  // namespace

Status write_spherical_image(const SphericalImage& image, const std::string& path, Layout layout,
                             const ImageSource* like) {
  if (image.empty() || image.channels() < 1) return Status::Invalid(path + ": nothing to write (empty image)");
  if (layout == Layout::kAuto) {
    if (like && like->layout != Layout::kAuto) layout = like->layout;
    else if (!fs::path(path).has_extension()) layout = Layout::kFaces;
    else if (image.geometry() == ImageGeometry::kEquirect) layout = Layout::kEquirect;
    else return Status::Invalid(path + ": layout auto needs a source to imitate or a folder (faces)");
  }
  if (layout != Layout::kEquirect && image.geometry() != ImageGeometry::kCube) {
    return Status::Invalid(path + ": layout " + std::string(to_string(layout)) + " needs a cube image, this one is equirect");
  }
  switch (layout) {
    case Layout::kFaces: return write_faces(image, path, like);
    case Layout::kEquirect: {
      if (image.geometry() == ImageGeometry::kEquirect) {
        RawImage raw = blank(image.width(), image.height(), image.channels());
        raw.data = image.data();
        return write_raw(raw, path);
      }
      // A cube of face n resamples to 4n x 2n: the equator keeps the cube's texel density.
      SphericalImage equirect = SphericalImage::equirect(4 * image.width(), 2 * image.width(), image.channels());
      equirect.fill([&](const Vec3& d, float* out) { image.lookup(d, out); });
      RawImage raw = blank(equirect.width(), equirect.height(), equirect.channels());
      raw.data = std::move(equirect.data());
      return write_raw(raw, path);
    }
    default: {
      const CubeLayoutGeometry geometry = single_image_cube_layout(layout, image.width());
      std::vector<RawImage> raw(1, blank(geometry.width, geometry.height, image.channels()));
      cube_to_regions(image, geometry.regions, raw);
      return write_raw(raw[0], path);
    }
  }
}

Status write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  const fs::path target(path);
  SPHC_RETURN_IF_ERROR(check_destination(target));
  const fs::path temporary = temporary_path(target);
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (!file) return Status::Io(path + ": cannot create a temporary file in its folder");
  const bool written = bytes.empty() || std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  const bool flushed = std::fflush(file) == 0;
  const bool closed = std::fclose(file) == 0;
  if (!written || !flushed || !closed) {
    std::error_code ec;
    fs::remove(temporary, ec);
    return Status::Io(path + ": write failed (" + std::to_string(bytes.size()) + " bytes)");
  }
  return commit(temporary, target);
}

}  // namespace sphc
