// The fast path of the EXR reader (exr_file.cpp) for the most common HDR file: scanlines with
// ZIP or ZIPS compression. OpenEXR 3.1 inflates with zlib and undoes its byte predictor one byte
// at a time through memory; here each chunk is inflated with libdeflate and the predictor runs
// with its carry in a register, chunks in parallel (OpenEXR's core API, one context, one decode
// pipeline per chunk). Same bytes out as OpenEXR: the predictor and interleaving are the format's.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/status.h"

namespace sphc {

// Reads part 0 of `path` (a scanline ZIP/ZIPS file whose data window is `width` wide) into
// `out`: the channels named in `names`, interleaved in that order, converted to float.
Status read_exr_zip_scanlines(const std::string& path, std::span<const std::string> names, int width, float* out);

}  // namespace sphc
