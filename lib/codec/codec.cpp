#include "codec/codec.h"

#include <algorithm>

#include "model/registry.h"

namespace sphc {

std::vector<uint8_t> encode_blob(const Model& model) {
  format::Blob blob;
  blob.header.kind = model.kind();
  blob.header.model_version = model.model_version();
  blob.header.domain = model.context().domain;
  blob.header.channels = model.channels();
  blob.header.precision = model.context().precision;
  blob.header.format_version = format::format_version_for(blob.header.precision);
  format::ByteWriter config, payload;
  model.write_config(config);
  model.write_payload(payload);
  blob.config = config.take();
  blob.payload = payload.take();
  return format::write_blob(blob);
}

Result<DecodedBlob> decode_blob(std::span<const uint8_t> bytes) {
  auto blob = format::read_blob(bytes);
  if (!blob.ok()) return blob.status();
  const format::BlobHeader& h = blob->header;
  const ModelFamily* family = Registry::instance().find(h.kind);
  if (family == nullptr) {
    return Status::Corrupt("model kind " + std::string(format::to_string(h.kind)) + " is not available in this build");
  }
  // An encoder never writes a domain its family does not support, so such a blob is corrupt.
  if (std::find(family->domains.begin(), family->domains.end(), h.domain) == family->domains.end()) {
    return Status::Corrupt(family->name + " blob on the " + std::string(to_string(h.domain)) +
                           " domain, which the model does not support");
  }
  if (h.precision == format::Precision::kQuantized && !family->quantized) {
    return Status::Corrupt(family->name + " blob with quantized storage, which the model does not have");
  }
  ModelContext context;
  context.domain = h.domain;
  context.channels = h.channels;
  context.precision = h.precision;
  context.blob_model_version = h.model_version;
  format::ByteReader config(blob->config, std::string(family->name) + " config");
  auto model = family->decode(config, context);
  if (!model.ok()) return Status::Corrupt(model.status().message());
  SPHC_RETURN_IF_ERROR(config.finish());
  if (h.model_version > model.value()->model_version()) {
    return Status::Corrupt(family->name + " model version " + std::to_string(h.model_version) +
                           " is newer than this build's " + std::to_string(model.value()->model_version()));
  }
  // A blob carries the lowest version that holds its config (SPEC.md): an older one would
  // decode to a model that re-encodes to other bytes.
  if (h.model_version < model.value()->model_version()) {
    return Status::Corrupt(family->name + " model version " + std::to_string(h.model_version) +
                           " cannot hold this config, which needs version " +
                           std::to_string(model.value()->model_version()));
  }
  format::ByteReader payload(blob->payload, std::string(family->name) + " payload");
  const Status read = model.value()->read_payload(payload);
  if (!read.ok()) return Status::Corrupt(read.message());
  SPHC_RETURN_IF_ERROR(payload.finish());
  DecodedBlob out;
  out.header = h;
  out.model = std::move(model.value());
  out.total_bytes = bytes.size();
  out.config_bytes = blob->config.size();
  out.payload_bytes = blob->payload.size();
  return out;
}

}  // namespace sphc
