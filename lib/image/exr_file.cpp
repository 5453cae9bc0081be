// EXR through OpenEXR (exr_file.h).
#include "image/exr_file.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <string_view>
#include <thread>
#include <vector>

#include "image/exr_zip_scanlines.h"

namespace sphc {

namespace {

// OpenEXR decodes and encodes chunks on its global thread pool; the bytes do not depend on the
// thread count. Set once, before the first file is opened (files take the count at opening).
void use_all_cores_for_exr() {
  static std::once_flag once;
  std::call_once(once, [] { Imf::setGlobalThreadCount(static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))); });
}

bool equals_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

// A channel name split as OpenImageIO orders channels: layer ("diffuse." or ""), then the rank
// of the suffix among the well-known names, then the suffix.
struct ChannelKey {
  std::string name, layer, suffix;
  int rank = 0;
  Imf::PixelType type = Imf::FLOAT;
};

ChannelKey channel_key(const std::string& name, Imf::PixelType type) {
  static constexpr std::array<std::string_view, 20> kWellKnown = {
      "R", "Red", "G", "Green", "B", "Blue", "Y", "real", "imag", "A",
      "Alpha", "AR", "RA", "AG", "GA", "AB", "BA", "Z", "Depth", "Zback"};
  const size_t dot = name.find_last_of('.');
  ChannelKey key{name, dot == std::string::npos ? std::string() : name.substr(0, dot + 1),
                 dot == std::string::npos ? name : name.substr(dot + 1), 0, type};
  const auto known = std::find_if(kWellKnown.begin(), kWellKnown.end(),
                                  [&](std::string_view w) { return equals_ignoring_case(key.suffix, w); });
  key.rank = known == kWellKnown.end() ? 10000 : static_cast<int>(known - kWellKnown.begin());
  return key;
}

class ExrInput final : public RasterInput {
 public:
  ExrInput(std::string path, std::unique_ptr<Imf::InputFile> file, std::vector<ChannelKey> channels, RasterHeader header)
      : path_(std::move(path)), file_(std::move(file)), channels_(std::move(channels)) {
    header_ = std::move(header);
    const Imf::Header& h = file_->header();
    zip_scanlines_ = !h.hasTileDescription() &&
                     (h.compression() == Imf::ZIP_COMPRESSION || h.compression() == Imf::ZIPS_COMPRESSION);
  }

  Status read(std::span<const int> wanted, float* out) override {
    const size_t count = wanted.size();
    SPHC_RETURN_IF_ERROR(zip_scanlines_ ? read_zip_scanlines(wanted, out) : read_through_input_file(wanted, out));
    // OpenEXR converts uint to float as is; integer samples are scaled to [0, 1] like every
    // other integer format (and as OpenImageIO does).
    const size_t samples = static_cast<size_t>(header_.width) * header_.height * count;
    for (size_t k = 0; k < count; ++k) {
      if (channels_[wanted[k]].type != Imf::UINT) continue;
      const float scale = 1.0f / static_cast<float>(std::numeric_limits<uint32_t>::max());
      for (size_t s = k; s < samples; s += count) out[s] *= scale;
    }
    return Status::Ok();
  }

 private:
  Status read_zip_scanlines(std::span<const int> wanted, float* out) {
    std::vector<std::string> names;
    for (int c : wanted) names.push_back(channels_[c].name);
    return read_exr_zip_scanlines(path_, names, header_.width, out);
  }

  Status read_through_input_file(std::span<const int> wanted, float* out) {
    const Imath::Box2i window = file_->header().dataWindow();
    const size_t pixel_stride = wanted.size() * sizeof(float);
    Imf::FrameBuffer frame;
    for (size_t k = 0; k < wanted.size(); ++k) {
      frame.insert(channels_[wanted[k]].name,
                   Imf::Slice::Make(Imf::FLOAT, out + k, window, pixel_stride, pixel_stride * header_.width));
    }
    try {
      file_->setFrameBuffer(frame);
      file_->readPixels(window.min.y, window.max.y);
    } catch (const std::exception& e) {
      return Status::Io(path_ + ": cannot read pixels: " + e.what());
    }
    return Status::Ok();
  }

  std::string path_;
  std::unique_ptr<Imf::InputFile> file_;
  std::vector<ChannelKey> channels_;  // in OpenImageIO's order
  bool zip_scanlines_ = false;        // the common case, read by exr_zip_scanlines.h
};

// Names of `channels` channels as OpenImageIO gives them by default (one channel: "Y").
std::string channel_name(int channels, int c) {
  if (channels == 1) return "Y";
  static constexpr std::array<const char*, 4> kNames = {"R", "G", "B", "A"};
  return c < 4 ? kNames[c] : "channel" + std::to_string(c);
}

}  // namespace

bool is_exr_file(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) return false;
  unsigned char magic[4] = {};
  return std::fread(magic, 1, sizeof magic, file.get()) == sizeof magic &&
         std::memcmp(magic, "\x76\x2f\x31\x01", sizeof magic) == 0;
}

Result<std::unique_ptr<RasterInput>> open_exr(const std::string& path) {
  use_all_cores_for_exr();
  std::unique_ptr<Imf::InputFile> file;
  try {
    file = std::make_unique<Imf::InputFile>(path.c_str());
  } catch (const std::exception& e) {
    return Status::Io(path + ": cannot read image: " + e.what());
  }
  const Imf::Header& header = file->header();
  std::vector<ChannelKey> channels;
  for (auto c = header.channels().begin(); c != header.channels().end(); ++c) {
    if (c.channel().xSampling != 1 || c.channel().ySampling != 1) {
      return Status::BadImage(path + ": subsampled channels are not supported (channel \"" + c.name() + "\" has sampling " +
                              std::to_string(c.channel().xSampling) + "," + std::to_string(c.channel().ySampling) + ")");
    }
    channels.push_back(channel_key(c.name(), c.channel().type));
  }
  std::sort(channels.begin(), channels.end(), [](const ChannelKey& a, const ChannelKey& b) {
    if (a.layer != b.layer) return a.layer < b.layer;
    if (a.rank != b.rank) return a.rank < b.rank;
    return a.suffix < b.suffix;
  });
  const Imath::Box2i window = header.dataWindow();
  const int64_t width = int64_t{window.max.x} - window.min.x + 1, height = int64_t{window.max.y} - window.min.y + 1;
  if (width > std::numeric_limits<int>::max() || height > std::numeric_limits<int>::max()) {
    return Status::BadImage(path + ": data window " + std::to_string(width) + "x" + std::to_string(height) + " is too large");
  }
  RasterHeader raster;
  raster.width = static_cast<int>(std::max<int64_t>(width, 0));
  raster.height = static_cast<int>(std::max<int64_t>(height, 0));
  raster.channels = static_cast<int>(channels.size());
  for (int c = 0; c < raster.channels; ++c) {
    if (equals_ignoring_case(channels[c].suffix, "A") || equals_ignoring_case(channels[c].suffix, "Alpha")) {
      raster.alpha_channel = c;
      break;
    }
  }
  return std::unique_ptr<RasterInput>(
      std::make_unique<ExrInput>(path, std::move(file), std::move(channels), std::move(raster)));
}

Status write_exr(const std::string& path, int width, int height, int channels, const float* pixels) {
  use_all_cores_for_exr();
  Imf::Header header(width, height);
  header.compression() = Imf::ZIP_COMPRESSION;
  Imf::FrameBuffer frame;
  const size_t pixel_stride = static_cast<size_t>(channels) * sizeof(float);
  for (int c = 0; c < channels; ++c) {
    const std::string name = channel_name(channels, c);
    header.channels().insert(name, Imf::Channel(Imf::FLOAT));
    frame.insert(name, Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(pixels + c)), pixel_stride,
                                  pixel_stride * width));
  }
  try {
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(frame);
    file.writePixels(height);
  } catch (const std::exception& e) {
    return Status::Io(std::string("write failed: ") + e.what());
  }
  return Status::Ok();
}

}  // namespace sphc
