// Models to blobs and back: the model's config and payload framed by format/blob.h.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/status.h"
#include "format/blob.h"
#include "model/model.h"

namespace sphc {

std::vector<uint8_t> encode_blob(const Model& model);

struct DecodedBlob {
  format::BlobHeader header;
  std::unique_ptr<Model> model;
  size_t total_bytes = 0, config_bytes = 0, payload_bytes = 0;
};

// Validates the frame (format::read_blob), builds the model from its config and reads the
// payload; every failure is a kCorruptBlob status with its own message.
Result<DecodedBlob> decode_blob(std::span<const uint8_t> bytes);

}  // namespace sphc
