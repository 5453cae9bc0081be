// wavelet2d q, Model_Version 4: the neighbourhood contexts of the subband coder. Older blobs
// (versions 1-3, parent contexts only) must keep decoding as they were coded, and the new
// contexts must pay for themselves on real data.
#include <catch2/catch.hpp>

#include <bit>

#include "codec/codec.h"
#include "core/point_sets.h"
#include "format/blob.h"
#include "format/quantizer.h"
#include "sample_maps.h"
#include "wavelet/subband_coder.h"
#include "wavelet_test_util.h"

namespace sphc {
using namespace wavelet_test;

namespace {
std::vector<float> eval_at(const Model& model, const std::vector<Vec3>& dirs) {
  std::vector<float> out(dirs.size() * static_cast<size_t>(model.channels()));
  model.eval_batch(dirs, out.data());
  return out;
}
}  // namespace

TEST_CASE("wavelet2d q: version 1-3 blobs decode with the parent contexts, version 4 with the neighbourhood ones",
          "[wavelet][quantized]") {
  // The real LDR cube map of samples/ (6 x 512^2 JPEG faces) at 1.5 KB: 256^2 charts.
  auto read = read_spherical_image(testing::sample_path("quake-redeclipse-sunsetflat"), {});
  REQUIRE(read.ok());
  const Target target(read->image, Domain::kSphere);
  auto model = fit_model("wavelet2d:map=cube", target, 1500, Precision::kQuantized);
  const int n = model->describe()["size"].get<int>();
  REQUIRE(n == 256);
  const std::vector<uint8_t> blob_v4 = encode_blob(*model);
  auto parsed = format::read_blob(blob_v4);
  REQUIRE(parsed.ok());
  CHECK(parsed->header.model_version == 4);

  // The payload: u16 step code, then the coded planes (6 charts x opponent y, u, v).
  const std::vector<uint8_t>& payload = parsed->payload;
  const std::vector<uint8_t> classes = {0, 1, 1, 0, 1, 1, 0, 1, 1, 0, 1, 1, 0, 1, 1, 0, 1, 1};
  const int levels = std::countr_zero(static_cast<unsigned>(n));
  const SubbandLayout neighbourhood{18, n, levels, SubbandContexts::kNeighbourhood};
  const SubbandLayout parent{18, n, levels, SubbandContexts::kParent};
  const std::span<const uint8_t> coded(payload.begin() + 2, payload.end());
  const std::vector<int32_t> q = decode_subbands(neighbourhood, coded, classes, format::kMaxQuantized);
  REQUIRE(encode_subbands(neighbourhood, q, classes) == std::vector<uint8_t>(coded.begin(), coded.end()));

  // The same coefficients as the first quantized encoders coded them, in a version-1 blob.
  const std::vector<uint8_t> coded_parent = encode_subbands(parent, q, classes);
  format::Blob old = *parsed;
  old.header.model_version = 1;
  old.payload.assign(payload.begin(), payload.begin() + 2);
  old.payload.insert(old.payload.end(), coded_parent.begin(), coded_parent.end());
  const std::vector<uint8_t> blob_v1 = format::write_blob(old);
  auto decoded_v1 = decode_blob(blob_v1);
  INFO(decoded_v1.status().message());
  REQUIRE(decoded_v1.ok());
  auto decoded_v4 = decode_blob(blob_v4);
  REQUIRE(decoded_v4.ok());
  const std::vector<Vec3> dirs = golden_ratio_points(500);
  const std::vector<float> expected = eval_at(*model, dirs);
  CHECK(eval_at(*decoded_v1->model, dirs) == expected);
  CHECK(eval_at(*decoded_v4->model, dirs) == expected);
  // Each re-encodes to its own bytes: the version keeps saying which contexts the payload has.
  CHECK(encode_blob(*decoded_v1->model) == blob_v1);
  CHECK(encode_blob(*decoded_v4->model) == blob_v4);
  // Read with the wrong contexts, the same payload is other coefficients.
  format::Blob mislabelled = old;
  mislabelled.header.model_version = 4;
  auto wrong = decode_blob(format::write_blob(mislabelled));
  if (wrong.ok()) CHECK(eval_at(*wrong->model, dirs) != expected);

  // What version 4 buys on this real map: the same coefficients in fewer bytes.
  INFO("neighbourhood contexts " << coded.size() << " B, parent contexts " << coded_parent.size() << " B");
  CHECK(coded.size() < 0.95 * coded_parent.size());
}

}  // namespace sphc
