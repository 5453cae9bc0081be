// Fuzz target: any byte string given to decode_blob is either refused with a Status or decodes
// to a model that evaluates without crashing and re-encodes to exactly the same bytes (the
// format has one encoding per model: SPEC.md, minimal varints, pinned fields).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "codec/codec.h"
#include "core/point_sets.h"
#include "format/blob.h"
#include "format/crc32.h"

namespace {

void check_decode(std::span<const uint8_t> bytes) {
  const size_t size = bytes.size();
  auto decoded = sphc::decode_blob(bytes);
  if (!decoded.ok()) {
    if (decoded.status().ok()) __builtin_trap();  // a refusal must carry an error
    return;
  }
  const sphc::Model& model = *decoded->model;
  if (model.channels() < 1 || model.channels() > sphc::format::kMaxChannels) __builtin_trap();
  // A few directions, the poles and the cube's edge and corner directions among them.
  std::vector<sphc::Vec3> dirs = sphc::golden_ratio_points(13);
  dirs.insert(dirs.end(), {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-0.0, 1, 0}, {0.5773502691896258, 0.5773502691896258,
                                                                                0.5773502691896258}});
  std::vector<float> out(dirs.size() * static_cast<size_t>(model.channels()));
  model.eval_batch(dirs, out.data());
  for (const sphc::Vec3& d : dirs) model.eval(d, out.data());
  const std::vector<uint8_t> again = sphc::encode_blob(model);
  if (again.size() != size || !std::equal(again.begin(), again.end(), bytes.begin())) __builtin_trap();
  if (decoded->total_bytes != size) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> bytes(data, size);
  check_decode(bytes);
  // The fuzzer cannot forge a CRC-32, so almost every mutation stops at the checksum. The same
  // input with its last four bytes replaced by the right checksum reaches the header fields,
  // the configs and the payloads of every model.
  if (size >= 4) {
    std::vector<uint8_t> fixed(bytes.begin(), bytes.end());
    const uint32_t crc = sphc::format::crc32(std::span<const uint8_t>(fixed).first(size - 4));
    for (int i = 0; i < 4; ++i) fixed[size - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
    check_decode(fixed);
  }
  return 0;
}
