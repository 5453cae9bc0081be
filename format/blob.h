// The sphc blob: header, model configuration, payload, checksum. Normative text: SPEC.md.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/sphere.h"
#include "core/status.h"
#include "format/model_kind.h"

namespace sphc::format {

inline constexpr uint8_t kMagic[4] = {'S', 'P', 'H', 'C'};
// The newest version this build reads and writes (format_version_for picks per blob).
inline constexpr uint8_t kFormatVersion = 2;
inline constexpr int kMaxChannels = 4;

struct BlobHeader {
  uint8_t format_version = 1;  // encoders write format_version_for(precision)
  ModelKind kind = ModelKind::kCube;
  uint8_t model_version = 1;
  Domain domain = Domain::kSphere;
  int channels = 3;
  Precision precision = Precision::kF32;
};

struct Blob {
  BlobHeader header;
  std::vector<uint8_t> config;   // model configuration (resolution, kernel, ...)
  std::vector<uint8_t> payload;  // model parameters
};

// Bytes of a blob with the given config and payload sizes, header and checksum included.
size_t blob_size(size_t config_bytes, size_t payload_bytes);
// Bytes that are not payload: everything blob_size() adds around a payload of payload_bytes
// (the payload length's varint grows with it: 1 byte below 128, 2 below 16384, ...).
inline size_t blob_overhead(size_t config_bytes, size_t payload_bytes) {
  return blob_size(config_bytes, payload_bytes) - payload_bytes;
}
// The overhead around an empty payload: a lower bound, payload_bytes >= 128 add 1 to 9 bytes.
inline size_t blob_overhead(size_t config_bytes) { return blob_overhead(config_bytes, 0); }

std::vector<uint8_t> write_blob(const Blob& blob);

// Validates everything the format defines (magic, version, known model kind, reserved bits,
// lengths, checksum) before returning; never reads out of bounds, never allocates more than
// the input size.
Result<Blob> read_blob(std::span<const uint8_t> bytes);

}  // namespace sphc::format
