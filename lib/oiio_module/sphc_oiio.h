// The C interface of the OpenImageIO module (libsphc_oiio.so), which sphc dlopen()s the first
// time it reads or writes a file that is not EXR (lib/image/oiio_module.cpp). OpenImageIO and
// its ~260 shared libraries live behind this interface so that a process that only touches EXR
// files (read in-process through OpenEXR, lib/image/exr_file.cpp) never loads them.
//
// Plain C types only: the module and sphc may be built at different times, and a C interface
// keeps the contract to what is written here. Errors are written into `error` (NUL-terminated,
// truncated to `error_size`); they do not name the file, the caller does.
#pragma once

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

// Bumped whenever a declaration below changes; sphc refuses a module of another version.
#define SPHC_OIIO_ABI_VERSION 1

// The header facts sphc checks before it reads any pixel (OpenImageIO's ImageSpec of subimage 0).
typedef struct sphc_oiio_header {
  int width, height, depth, channels;
  int alpha_channel;         // -1 when none
  int dds_cube;              // 1 for a DDS cube map, which OpenImageIO exposes as a 1:6 strip
  char dds_cube_sides[64];   // its "dds:CubeMapSides", e.g. "+x -x +y -y +z -z"
} sphc_oiio_header;

typedef struct sphc_oiio_input sphc_oiio_input;

#define SPHC_OIIO_EXPORT __attribute__((visibility("default")))

SPHC_OIIO_EXPORT int sphc_oiio_abi_version(void);
// Opens `path` and fills `header`; NULL on failure.
SPHC_OIIO_EXPORT sphc_oiio_input* sphc_oiio_open(const char* path, sphc_oiio_header* header, char* error,
                                                 size_t error_size);
// Reads the whole image as floats (integer formats scaled to [0, 1]), the `count` file channels
// listed in `channels` interleaved in that order, into `out` (width * height * count floats).
// 0 on success.
SPHC_OIIO_EXPORT int sphc_oiio_read(sphc_oiio_input* input, const int* channels, int count, float* out,
                                    char* error, size_t error_size);
SPHC_OIIO_EXPORT void sphc_oiio_close(sphc_oiio_input* input);
// Writes a width x height image of `channels` interleaved samples (float, or uint8 when `uint8`)
// to `path`, in the format its extension names; one channel is named "Y". 0 on success.
SPHC_OIIO_EXPORT int sphc_oiio_write(const char* path, int width, int height, int channels, int uint8,
                                     const void* pixels, char* error, size_t error_size);

#ifdef __cplusplus
}
#endif
