#include "model/model.h"

#include "format/blob.h"

namespace sphc {

void Model::eval_batch(std::span<const Vec3> dirs, float* out) const {
  const int c = channels();
  for (size_t i = 0; i < dirs.size(); ++i) eval(dirs[i], out + i * c);
}

size_t model_payload_size(const Model& model) {
  format::ByteWriter payload;
  model.write_payload(payload);
  return payload.size();
}

size_t model_blob_size(const Model& model) {
  format::ByteWriter config;
  model.write_config(config);
  return format::blob_size(config.size(), model_payload_size(model));
}

}  // namespace sphc
