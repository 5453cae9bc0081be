// The OpenImageIO module: every non-EXR image file sphc reads or writes (sphc_oiio.h).
#include "sphc_oiio.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

struct sphc_oiio_input {
  std::unique_ptr<OIIO::ImageInput> image;
};

namespace {

void set_error(char* error, size_t error_size, const std::string& message) {
  if (error_size > 0) std::snprintf(error, error_size, "%s", message.c_str());
}

}  // namespace

extern "C" {

int sphc_oiio_abi_version(void) { return SPHC_OIIO_ABI_VERSION; }

// No exception crosses the C interface: each entry point turns them into an error message.
sphc_oiio_input* sphc_oiio_open(const char* path, sphc_oiio_header* header, char* error, size_t error_size) try {
  auto input = std::make_unique<sphc_oiio_input>();
  input->image = OIIO::ImageInput::open(path);
  if (!input->image) {
    set_error(error, error_size, OIIO::geterror());
    return nullptr;
  }
  const OIIO::ImageSpec& spec = input->image->spec();
  *header = sphc_oiio_header{};
  header->width = spec.width;
  header->height = spec.height;
  header->depth = spec.depth;
  header->channels = spec.nchannels;
  header->alpha_channel = spec.alpha_channel;
  header->dds_cube = std::string_view(input->image->format_name()) == "dds" &&
                     spec.get_string_attribute("textureformat") == "CubeFace Environment";
  if (header->dds_cube) {
    std::snprintf(header->dds_cube_sides, sizeof header->dds_cube_sides, "%s",
                  spec.get_string_attribute("dds:CubeMapSides").c_str());
  }
  return input.release();
} catch (const std::exception& e) {
  set_error(error, error_size, e.what());
  return nullptr;
}

int sphc_oiio_read(sphc_oiio_input* input, const int* channels, int count, float* out, char* error,
                   size_t error_size) try {
  const OIIO::ImageSpec& spec = input->image->spec();
  const size_t pixels = static_cast<size_t>(spec.width) * spec.height;
  std::vector<float> all(pixels * spec.nchannels);
  if (!input->image->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data())) {
    set_error(error, error_size, input->image->geterror());
    return 1;
  }
  for (size_t p = 0; p < pixels; ++p) {
    for (int c = 0; c < count; ++c) out[p * count + c] = all[p * spec.nchannels + channels[c]];
  }
  return 0;
} catch (const std::exception& e) {
  set_error(error, error_size, e.what());
  return 1;
}

void sphc_oiio_close(sphc_oiio_input* input) { delete input; }

int sphc_oiio_write(const char* path, int width, int height, int channels, int uint8, const void* pixels,
                    char* error, size_t error_size) try {
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
  if (!out) {
    set_error(error, error_size, "no writer for this format: " + OIIO::geterror());
    return 1;
  }
  const OIIO::TypeDesc type = uint8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT;
  OIIO::ImageSpec spec(width, height, channels, type);
  if (channels == 1) spec.channelnames = {"Y"};
  if (!out->open(path, spec)) {
    set_error(error, error_size, "cannot write: " + out->geterror());
    return 1;
  }
  const bool written = out->write_image(type, pixels);
  const std::string write_error = written ? std::string() : out->geterror();
  const bool closed = out->close();
  if (!written || !closed) {
    set_error(error, error_size, "write failed: " + (written ? out->geterror() : write_error));
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  set_error(error, error_size, e.what());
  return 1;
}

}  // extern "C"
