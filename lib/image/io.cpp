// Reading spherical images: one file in a single-image layout, or a set of six face files.
// How files are found and named is in io_folder.cpp, writing in io_write.cpp, the cube
// conventions in io_faces.cpp.
#include "image/io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

#include "image/io_faces.h"
#include "image/raster_file.h"

namespace sphc {

namespace fs = std::filesystem;

std::string_view to_string(Layout layout) {
  switch (layout) {
    case Layout::kAuto: return "auto";
    case Layout::kFaces: return "faces";
    case Layout::kHorizontalCross: return "hcross";
    case Layout::kVerticalCross: return "vcross";
    case Layout::kHorizontalStrip: return "hstrip";
    case Layout::kVerticalStrip: return "vstrip";
    case Layout::kEquirect: return "equirect";
  }
  return "unknown";
}

std::optional<Layout> layout_from_string(std::string_view s) {
  for (Layout l : {Layout::kAuto, Layout::kFaces, Layout::kHorizontalCross, Layout::kVerticalCross,
                   Layout::kHorizontalStrip, Layout::kVerticalStrip, Layout::kEquirect}) {
    if (s == to_string(l)) return l;
  }
  if (s == "cross") return Layout::kHorizontalCross;
  if (s == "strip") return Layout::kHorizontalStrip;
  return std::nullopt;
}

namespace {

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// An opened image file and the header facts the readers check before reading any pixel.
struct OpenedImage {
  std::unique_ptr<RasterInput> input;
  int width = 0, height = 0, file_channels = 0;
  std::vector<int> kept_channels;  // which file channels become image channels
  bool dds_cube = false;           // a DDS cube map, which OpenImageIO exposes as a 1:6 strip
};

Result<OpenedImage> open_image(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::Io(path + ": no such file");
  if (!fs::is_regular_file(path, ec)) return Status::Io(path + ": not a regular file");
  Result<std::unique_ptr<RasterInput>> input = open_raster(path);
  if (!input) return input.status();
  OpenedImage opened;
  opened.input = std::move(*input);
  const RasterHeader& spec = opened.input->header();
  opened.width = spec.width;
  opened.height = spec.height;
  opened.file_channels = spec.channels;
  if (spec.depth > 1) return Status::BadImage(path + ": volume images (depth " + std::to_string(spec.depth) + ") are not spherical images");
  if (spec.width <= 0 || spec.height <= 0 || spec.channels <= 0) {
    return Status::BadImage(path + ": empty image (" + size_text(spec.width, spec.height) + ", " +
                            std::to_string(spec.channels) + " channels)");
  }
  // Alpha is dropped; 3 or more colour channels keep the first three; 2 keep the first.
  std::vector<int> colour;
  for (int c = 0; c < spec.channels; ++c) {
    if (c != spec.alpha_channel) colour.push_back(c);
  }
  if (colour.empty()) colour.push_back(0);  // a lone channel is the data, whatever its name
  colour.resize(colour.size() >= 3 ? 3 : 1);
  opened.kept_channels = colour;
  opened.dds_cube = spec.dds_cube;
  if (opened.dds_cube && spec.dds_cube_sides != "+x -x +y -y +z -z") {
    return Status::BadImage(path + ": DDS cube map with sides \"" + spec.dds_cube_sides +
                            "\"; all six (+x -x +y -y +z -z) are needed");
  }
  return opened;
}

// Reads the pixels of an opened image (after its header passed every check).
Result<RawImage> read_pixels(OpenedImage& opened, const std::string& path) {
  RawImage raw;
  raw.path = path;
  raw.width = opened.width;
  raw.height = opened.height;
  raw.channels = static_cast<int>(opened.kept_channels.size());
  raw.data.resize(static_cast<size_t>(opened.width) * opened.height * raw.channels);
  SPHC_RETURN_IF_ERROR(opened.input->read(opened.kept_channels, raw.data.data()));
  opened.input.reset();  // closes the file
  return raw;
}

Status check_finite(const RawImage& raw) {
  // A branch-free scan first (exponent bits all ones: Inf or NaN), which the compiler
  // vectorizes; the pixel-by-pixel search for the message only when it finds something.
  uint32_t non_finite = 0;
  for (float v : raw.data) {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    non_finite |= static_cast<uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
  }
  if (non_finite == 0) return Status::Ok();
  for (int y = 0; y < raw.height; ++y) {
    for (int x = 0; x < raw.width; ++x) {
      const float* p = raw.pixel(x, y);
      for (int c = 0; c < raw.channels; ++c) {
        if (!std::isfinite(p[c])) {
          return Status::BadImage(raw.path + ": non-finite texel (" + (std::isnan(p[c]) ? "NaN" : "Inf") +
                                  ") at x=" + std::to_string(x) + ", y=" + std::to_string(y) + ", channel " +
                                  std::to_string(c) + "; read with NonFinite::kReplace to replace such texels");
        }
      }
    }
  }
  return Status::Ok();
}

// NaN -> 0, +-Inf -> the largest finite magnitude of its channel with the same sign (io.h).
void replace_non_finite(SphericalImage& image) {
  const int channels = image.channels();
  std::vector<float> largest(channels, 0.0f);
  for (size_t p = 0; p < image.pixel_count(); ++p) {
    for (int c = 0; c < channels; ++c) {
      const float v = image.pixel(p)[c];
      if (std::isfinite(v)) largest[c] = std::max(largest[c], std::abs(v));
    }
  }
  for (size_t p = 0; p < image.pixel_count(); ++p) {
    for (int c = 0; c < channels; ++c) {
      float& v = image.pixel(p)[c];
      if (std::isnan(v)) v = 0.0f;
      else if (std::isinf(v)) v = std::copysign(largest[c], v);
    }
  }
}

Status check_pixel_budget(const std::string& what, size_t pixels, const ReadOptions& options) {
  if (pixels > options.max_pixels) {
    return Status::BadImage(what + ": " + std::to_string(pixels) + " pixels exceed the limit of " +
                            std::to_string(options.max_pixels) + " (ReadOptions::max_pixels)");
  }
  return Status::Ok();
}

// The single-image layout an image of w x h has, or kAuto when none.
Layout layout_of_size(int w, int h) {
  const int64_t W = w, H = h;
  if (W == 2 * H) return Layout::kEquirect;
  if (3 * W == 4 * H) return Layout::kHorizontalCross;
  if (4 * W == 3 * H) return Layout::kVerticalCross;
  if (W == 6 * H) return Layout::kHorizontalStrip;
  if (H == 6 * W) return Layout::kVerticalStrip;
  return Layout::kAuto;
}

std::string_view layout_shape(Layout layout) {
  switch (layout) {
    case Layout::kEquirect: return "2:1";
    case Layout::kHorizontalCross: return "4:3";
    case Layout::kVerticalCross: return "3:4";
    case Layout::kHorizontalStrip: return "6:1";
    case Layout::kVerticalStrip: return "1:6";
    default: return "six files";
  }
}

Result<LoadedImage> read_single_file(const std::string& path, Layout requested, const ReadOptions& options) {
  Result<OpenedImage> opened = open_image(path);
  if (!opened) return opened.status();
  const int w = opened->width, h = opened->height;
  SPHC_RETURN_IF_ERROR(check_pixel_budget(path, static_cast<size_t>(w) * h, options));
  Layout layout = requested;
  if (layout == Layout::kAuto) {
    layout = opened->dds_cube ? Layout::kVerticalStrip : layout_of_size(w, h);
    if (layout == Layout::kAuto) {
      return Status::BadImage(path + ": unrecognized layout: " + size_text(w, h) +
                              " is none of 2:1 equirect, 4:3 hcross, 3:4 vcross, 6:1 hstrip, 1:6 vstrip" +
                              (w == h ? " (a square image is one face: name the six files px, nx, ... or pass the folder)" : ""));
    }
  } else if (layout_of_size(w, h) != layout) {
    return Status::BadImage(path + ": layout " + std::string(to_string(layout)) + " needs a " +
                            std::string(layout_shape(layout)) + " image, the file is " + size_text(w, h));
  }
  const int n = layout == Layout::kEquirect ? h
                : layout == Layout::kHorizontalCross ? w / 4
                : layout == Layout::kVerticalCross ? w / 3
                : layout == Layout::kHorizontalStrip ? h
                                                     : w;
  if (n < 2) {
    return Status::BadImage(path + ": " + std::string(layout == Layout::kEquirect ? "equirect height" : "face size") +
                            " " + std::to_string(n) + " is below the minimum of 2 (" + size_text(w, h) + ")");
  }
  Result<RawImage> raw = read_pixels(*opened, path);
  if (!raw) return raw.status();
  if (options.non_finite == NonFinite::kError) SPHC_RETURN_IF_ERROR(check_finite(*raw));

  LoadedImage loaded;
  loaded.source.path = path;
  loaded.source.layout = layout;
  loaded.source.file_width = w;
  loaded.source.file_height = h;
  loaded.source.file_channels = opened->file_channels;
  if (layout == Layout::kEquirect) {
    // The file's rows and columns are the internal equirect's (spherical_image.h): row 0 on top.
    loaded.image = SphericalImage::equirect(w, h, raw->channels);
    loaded.image.data() = std::move(raw->data);
  } else {
    const CubeLayoutGeometry geometry = single_image_cube_layout(layout, n);
    loaded.image = cube_from_regions(std::span<const RawImage>(&*raw, 1), geometry.regions, n, raw->channels);
  }
  if (options.non_finite == NonFinite::kReplace) replace_non_finite(loaded.image);
  return loaded;
}

Result<LoadedImage> read_face_files(const std::string& path, const FaceSet& set, const ReadOptions& options) {
  // Every header is checked (sizes, squareness, budget) before any pixel is read.
  std::vector<OpenedImage> opened;
  size_t total = 0;
  for (int g = 0; g < kCubeFaces; ++g) {
    Result<OpenedImage> o = open_image(set.files[g]);
    if (!o) return o.status();
    const std::string& file = set.files[g];
    if (o->width != o->height) {
      return Status::BadImage(file + ": face is not square (" + size_text(o->width, o->height) + ")");
    }
    if (o->width < 2) return Status::BadImage(file + ": face size " + std::to_string(o->width) + " is below the minimum of 2");
    if (g > 0 && (o->width != opened[0].width)) {
      return Status::BadImage(file + ": faces differ in size (" + size_text(o->width, o->height) + " here, " +
                              size_text(opened[0].width, opened[0].height) + " in " + set.files[0] + ")");
    }
    // A gray face among colour faces is common in real skyboxes (Red Eclipse's jojo-city stores
    // its bottom face as gray): it is promoted to colour. Other mixtures cannot be reconciled.
    const size_t kept = o->kept_channels.size(), first = g > 0 ? opened[0].kept_channels.size() : kept;
    if (g > 0 && kept != first && kept != 1 && first != 1) {
      return Status::BadImage(file + ": faces differ in channel count (" + std::to_string(kept) + " here, " +
                              std::to_string(first) + " in " + set.files[0] + ")");
    }
    total += static_cast<size_t>(o->width) * o->height;
    SPHC_RETURN_IF_ERROR(check_pixel_budget(path + " (six faces)", total, options));
    opened.push_back(std::move(*o));
  }
  std::vector<RawImage> faces;
  for (int g = 0; g < kCubeFaces; ++g) {
    Result<RawImage> raw = read_pixels(opened[g], set.files[g]);
    if (!raw) return raw.status();
    if (options.non_finite == NonFinite::kError) SPHC_RETURN_IF_ERROR(check_finite(*raw));
    faces.push_back(std::move(*raw));
  }
  int channels = 1;
  for (const RawImage& face : faces) channels = std::max(channels, face.channels);
  for (RawImage& face : faces) {
    if (face.channels == channels) continue;
    std::vector<float> colour(face.data.size() * channels);
    for (size_t p = 0; p < face.data.size(); ++p) {
      for (int c = 0; c < channels; ++c) colour[p * channels + c] = face.data[p];
    }
    face.data = std::move(colour);
    face.channels = channels;
  }
  FaceRegions regions;
  for (int g = 0; g < kCubeFaces; ++g) regions[g] = FaceRegion{g, 0, 0, set.naming->orientation[g]};
  const int n = opened[0].width;
  LoadedImage loaded;
  loaded.image = cube_from_regions(faces, regions, n, faces[0].channels);
  if (options.non_finite == NonFinite::kReplace) replace_non_finite(loaded.image);
  loaded.source.path = path;
  loaded.source.layout = Layout::kFaces;
  loaded.source.face_files.assign(set.files.begin(), set.files.end());
  loaded.source.naming = std::string(set.naming->name);
  loaded.source.prefix = set.prefix;
  loaded.source.extension = set.extension;
  loaded.source.file_width = n;
  loaded.source.file_height = n;
  loaded.source.file_channels = opened[0].file_channels;
  return loaded;
}

}  // namespace

Result<LoadedImage> read_spherical_image(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::Io(path + ": no such file or folder");
  if (fs::is_directory(path, ec)) {
    if (options.layout != Layout::kAuto && options.layout != Layout::kFaces) {
      return Status::Invalid(path + ": a folder holds six faces; layout " + std::string(to_string(options.layout)) +
                             " needs one file");
    }
    Result<FaceSet> set = find_face_set_in_folder(path);
    if (!set) return set.status();
    return read_face_files(path, *set, options);
  }
  if (options.layout == Layout::kFaces) {
    Result<FaceSet> set = find_face_set_of_file(path);
    if (!set) return set.status();
    return read_face_files(path, *set, options);
  }
  if (options.layout == Layout::kAuto) {
    // One face of a set stands for the set when its five siblings are there.
    Result<FaceSet> set = find_face_set_of_file(path);
    if (set) return read_face_files(path, *set, options);
    Result<LoadedImage> single = read_single_file(path, options.layout, options);
    // A square file named like a face is a face whose set is incomplete: say that, not "layout".
    if (!single && single.status().message().find("unrecognized layout") != std::string::npos &&
        has_face_file_name(path)) {
      return set.status();
    }
    return single;
  }
  return read_single_file(path, options.layout, options);
}

Result<std::vector<uint8_t>> read_file(const std::string& path, size_t max_bytes) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::Io(path + ": no such file");
  if (!fs::is_regular_file(path, ec)) return Status::Io(path + ": not a regular file");
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) return Status::Io(path + ": cannot get the size: " + ec.message());
  if (size > max_bytes) {
    return Status::Io(path + ": " + std::to_string(size) + " bytes exceed the limit of " + std::to_string(max_bytes));
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) return Status::Io(path + ": cannot open for reading");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  if (size > 0 && std::fread(bytes.data(), 1, bytes.size(), file.get()) != bytes.size()) {
    return Status::Io(path + ": read failed");
  }
  // A file that grew since its size was taken is read only up to the size checked against the limit.
  return bytes;
}

}  // namespace sphc
