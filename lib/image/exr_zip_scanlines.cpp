// ZIP scanline EXR through OpenEXR's core API with libdeflate (exr_zip_scanlines.h).
#include "image/exr_zip_scanlines.h"

#include <OpenEXR/openexr.h>
#include <libdeflate.h>

#include <cstdint>
#include <cstring>
#include <memory>

#include "core/parallel.h"

namespace sphc {

namespace {

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// The format's ZIP chunk: zlib stream of the predicted bytes, the first half of the pixel bytes
// followed by the second half. Undone into decode->unpacked_buffer (allocated by the pipeline).
exr_result_t undo_zip(exr_decode_pipeline_t* decode) {
  const size_t packed = decode->chunk.packed_size, unpacked = decode->chunk.unpacked_size;
  if (packed == unpacked) {  // stored uncompressed: the pipeline already points unpacked at packed
    if (decode->unpacked_buffer != decode->packed_buffer) std::memcpy(decode->unpacked_buffer, decode->packed_buffer, unpacked);
    return EXR_ERR_SUCCESS;
  }
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> inflater(libdeflate_alloc_decompressor());
  thread_local std::vector<uint8_t> predicted;
  if (!inflater || !decode->unpacked_buffer) return EXR_ERR_OUT_OF_MEMORY;
  predicted.resize(unpacked);
  size_t produced = 0;
  if (libdeflate_zlib_decompress(inflater.get(), decode->packed_buffer, packed, predicted.data(), unpacked, &produced) !=
          LIBDEFLATE_SUCCESS ||
      produced != unpacked) {
    return EXR_ERR_CORRUPT_CHUNK;
  }
  // Predictor: each byte is stored as its difference from the previous one, plus 128.
  uint8_t previous = predicted[0];
  for (size_t k = 1; k < unpacked; ++k) {
    previous = static_cast<uint8_t>(previous + predicted[k] - 128);
    predicted[k] = previous;
  }
  // Interleaving: even output bytes come from the first half, odd ones from the second.
  uint8_t* out = static_cast<uint8_t*>(decode->unpacked_buffer);
  const uint8_t* first = predicted.data();
  const uint8_t* second = predicted.data() + (unpacked + 1) / 2;
  for (size_t k = 0; k + 1 < unpacked; k += 2) {
    out[k] = *first++;
    out[k + 1] = *second++;
  }
  if (unpacked % 2) out[unpacked - 1] = *first;
  return EXR_ERR_SUCCESS;
}

void ignore_error(exr_const_context_t, exr_result_t, const char*) {}

}  // namespace

Status read_exr_zip_scanlines(const std::string& path, std::span<const std::string> names, int width, float* out) {
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = &ignore_error;  // the messages are composed here, with the file name
  exr_context_t context = nullptr;
  auto failure = [&](exr_result_t code) {
    return Status::Io(path + ": cannot read pixels: " + exr_get_default_error_message(code));
  };
  if (exr_result_t rv = exr_start_read(&context, path.c_str(), &init); rv != EXR_ERR_SUCCESS) return failure(rv);
  std::unique_ptr<exr_context_t, void (*)(exr_context_t*)> closer(&context, [](exr_context_t* c) { exr_finish(c); });
  int32_t chunks = 0, lines_per_chunk = 0;
  exr_attr_box2i_t window{};
  if (exr_result_t rv = exr_get_chunk_count(context, 0, &chunks); rv != EXR_ERR_SUCCESS) return failure(rv);
  if (exr_result_t rv = exr_get_scanlines_per_chunk(context, 0, &lines_per_chunk); rv != EXR_ERR_SUCCESS) return failure(rv);
  if (exr_result_t rv = exr_get_data_window(context, 0, &window); rv != EXR_ERR_SUCCESS) return failure(rv);
  const size_t count = names.size();
  // Chunks of the image in groups, each group's result in its own slot; the first failure wins.
  constexpr size_t kChunksPerTask = 4;
  std::vector<exr_result_t> results(chunk_count(static_cast<size_t>(chunks), kChunksPerTask), EXR_ERR_SUCCESS);
  parallel_chunks(static_cast<size_t>(chunks), kChunksPerTask, 0, [&](size_t begin, size_t end, size_t task) {
    exr_decode_pipeline_t decode = EXR_DECODE_PIPELINE_INITIALIZER;
    exr_result_t rv = EXR_ERR_SUCCESS;
    std::vector<float> planes;
    std::vector<size_t> plane_of(count);  // the plane of each wanted channel
    for (size_t chunk = begin; chunk < end && rv == EXR_ERR_SUCCESS; ++chunk) {
      exr_chunk_info_t info{};
      const int y = window.min.y + static_cast<int>(chunk) * lines_per_chunk;
      rv = exr_read_scanline_chunk_info(context, 0, y, &info);
      if (rv != EXR_ERR_SUCCESS) break;
      rv = chunk == begin ? exr_decoding_initialize(context, 0, &info, &decode) : exr_decoding_update(context, 0, &info, &decode);
      if (rv != EXR_ERR_SUCCESS) break;
      // Every channel to its own plane of floats, then the wanted ones interleaved: OpenEXR
      // 3.1.5's unpackers into interleaved output ignore a reversed channel order (A B G R in the
      // file, R G B A out) and crash when a half channel is left out.
      const size_t plane = static_cast<size_t>(width) * info.height;
      planes.resize(plane * decode.channel_count);
      for (int c = 0; c < decode.channel_count; ++c) {
        exr_coding_channel_info_t& channel = decode.channels[c];
        channel.decode_to_ptr = reinterpret_cast<uint8_t*>(planes.data() + c * plane);
        channel.user_pixel_stride = sizeof(float);
        channel.user_line_stride = static_cast<int32_t>(width * sizeof(float));
        channel.user_data_type = EXR_PIXEL_FLOAT;
        channel.user_bytes_per_element = sizeof(float);
        for (size_t k = 0; k < count; ++k) {
          if (names[k] == channel.channel_name) plane_of[k] = static_cast<size_t>(c);
        }
      }
      rv = exr_decoding_choose_default_routines(context, 0, &decode);
      if (rv != EXR_ERR_SUCCESS) break;
      decode.decompress_fn = &undo_zip;
      rv = exr_decoding_run(context, 0, &decode);
      float* rows = out + static_cast<size_t>(info.start_y - window.min.y) * width * count;
      for (size_t p = 0; p < plane && rv == EXR_ERR_SUCCESS; ++p) {
        for (size_t k = 0; k < count; ++k) rows[p * count + k] = planes[plane_of[k] * plane + p];
      }
    }
    exr_decoding_destroy(context, &decode);
    results[task] = rv;
  });
  for (exr_result_t rv : results) {
    if (rv != EXR_ERR_SUCCESS) return failure(rv);
  }
  return Status::Ok();
}

}  // namespace sphc
