#include "format/blob.h"

#include <cstring>
#include <string>

#include "format/bytes.h"
#include "format/crc32.h"

namespace sphc::format {
namespace {

constexpr size_t kFixedHeaderBytes = 8;  // magic, version, kind, model version, packed byte
constexpr size_t kChecksumBytes = 4;

// Packed byte: bits 0-1 domain, 2-3 precision, 4-5 channels - 1, 6-7 reserved (zero).
uint8_t pack(const BlobHeader& h) {
  return static_cast<uint8_t>(static_cast<unsigned>(h.domain) | (static_cast<unsigned>(h.precision) << 2) |
                              (static_cast<unsigned>(h.channels - 1) << 4));
}

}  // namespace

size_t blob_size(size_t config_bytes, size_t payload_bytes) {
  return kFixedHeaderBytes + varint_size(config_bytes) + varint_size(payload_bytes) + config_bytes +
         payload_bytes + kChecksumBytes;
}

std::vector<uint8_t> write_blob(const Blob& blob) {
  ByteWriter w;
  for (uint8_t m : kMagic) w.u8(m);
  w.u8(blob.header.format_version);
  w.u8(static_cast<uint8_t>(blob.header.kind));
  w.u8(blob.header.model_version);
  w.u8(pack(blob.header));
  w.varint(blob.config.size());
  w.varint(blob.payload.size());
  w.append(blob.config);
  w.append(blob.payload);
  w.u32(crc32(w.bytes()));
  return w.take();
}

Result<Blob> read_blob(std::span<const uint8_t> bytes) {
  if (bytes.size() < 4 || std::memcmp(bytes.data(), kMagic, 4) != 0) {
    // An empty span may have a null data(), which memcmp must not see even for length 0.
    if (bytes.size() < 4 && (bytes.empty() || std::memcmp(bytes.data(), kMagic, bytes.size()) == 0)) {
      return Status::Corrupt("truncated blob: " + std::to_string(bytes.size()) + " bytes, shorter than the magic");
    }
    return Status::Corrupt("not an sphc blob: bad magic (expected \"SPHC\")");
  }
  ByteReader r(bytes, "header");
  r.take(4);
  Blob blob;
  BlobHeader& h = blob.header;
  h.format_version = r.u8();
  if (!r.ok()) return Status::Corrupt("truncated blob: the header ends after " + std::to_string(bytes.size()) + " bytes");
  if (h.format_version == 0 || h.format_version > kFormatVersion) {
    return Status::Corrupt("unsupported format version " + std::to_string(h.format_version) +
                           " (this build reads versions 1 to " + std::to_string(kFormatVersion) + ")");
  }
  const uint8_t kind = r.u8();
  h.model_version = r.u8();
  const uint8_t packed = r.u8();
  const uint64_t config_bytes = r.varint();
  const uint64_t payload_bytes = r.varint();
  if (!r.ok()) {
    if (!r.truncated()) return Status::Corrupt("bad blob header: " + r.status().message());
    return Status::Corrupt("truncated blob: the header ends after " + std::to_string(bytes.size()) + " bytes");
  }

  // Lengths first, so truncation and trailing bytes get their own messages, then the checksum
  // over everything before it, then the meaning of the fields.
  const size_t header_end = r.position();
  const uint64_t body = static_cast<uint64_t>(bytes.size()) - header_end;
  if (config_bytes > body || payload_bytes > body || config_bytes + payload_bytes + kChecksumBytes > body) {
    return Status::Corrupt("truncated blob: the header announces " +
                           std::to_string(config_bytes + payload_bytes + kChecksumBytes + header_end) +
                           " bytes, the file has " + std::to_string(bytes.size()));
  }
  const uint64_t expected = header_end + config_bytes + payload_bytes + kChecksumBytes;
  if (expected < bytes.size()) {
    return Status::Corrupt(std::to_string(bytes.size() - expected) + " trailing bytes after the blob's " +
                           std::to_string(expected) + " bytes");
  }
  const size_t crc_at = bytes.size() - kChecksumBytes;
  uint32_t stored = 0;
  for (int i = 0; i < 4; ++i) stored |= static_cast<uint32_t>(bytes[crc_at + i]) << (8 * i);
  if (stored != crc32(bytes.first(crc_at))) return Status::Corrupt("checksum mismatch: the blob is corrupt");

  if (!is_known_model_kind(kind)) {
    return Status::Corrupt("unknown model kind " + std::to_string(kind) + " (this build may be older than the blob)");
  }
  h.kind = static_cast<ModelKind>(kind);
  if ((packed & 0xC0u) != 0) return Status::Corrupt("reserved header bits are set");
  const unsigned domain = packed & 0x3u;
  const unsigned precision = (packed >> 2) & 0x3u;
  if (domain > 1) return Status::Corrupt("unknown domain " + std::to_string(domain));
  if (precision > 2) return Status::Corrupt("unknown storage precision " + std::to_string(precision));
  if (precision == 2 && h.format_version < 2) {
    return Status::Corrupt("storage precision 2 (quantized) needs format version 2, the blob says " +
                           std::to_string(h.format_version));
  }
  h.domain = static_cast<Domain>(domain);
  h.precision = static_cast<Precision>(precision);
  h.channels = static_cast<int>((packed >> 4) & 0x3u) + 1;
  if (h.model_version == 0) return Status::Corrupt("model version 0 is invalid");

  auto config = r.take(config_bytes);
  auto payload = r.take(payload_bytes);
  blob.config.assign(config.begin(), config.end());
  blob.payload.assign(payload.begin(), payload.end());
  return blob;
}

}  // namespace sphc::format
