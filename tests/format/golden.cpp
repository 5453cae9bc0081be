#include "format/golden.h"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "codec/codec.h"
#include "format/crc32.h"
#include "image/spherical_image.h"
#include "model/registry.h"
#include "target/target.h"

namespace sphc::test {

std::vector<GoldenCase> golden_cases() {
  return {{"cube_s2_c1_f32", 1, format::Precision::kF32},
          {"cube_s2_c1_f16", 1, format::Precision::kF16},
          {"cube_s2_c3_f32", 3, format::Precision::kF32},
          {"cube_s2_c3_f16", 3, format::Precision::kF16}};
}

double golden_function(const Vec3& d, int channel) {
  switch (channel) {
    case 0: return 0.75 + 0.5 * d.x - 0.25 * d.y + 0.125 * d.z * d.z;
    case 1: return 4.0 * d.x * d.y * d.z + d.x * d.x - 0.3;
    default: return -0.5 + 0.3 * d.x * d.y + 0.2 * d.z;  // mostly negative
  }
}

std::vector<uint8_t> make_golden_blob(const GoldenCase& c) {
  SphericalImage image = SphericalImage::cube(kGoldenTargetSize, c.channels);
  image.fill([&](const Vec3& d, float* out) {
    for (int ch = 0; ch < c.channels; ++ch) out[ch] = static_cast<float>(golden_function(d, ch));
  });
  const Target target(image, Domain::kSphere);
  ModelContext context;
  context.channels = c.channels;
  context.precision = c.precision;
  auto model = Registry::instance().create("cube:size=" + std::to_string(kGoldenFaceSize), context);
  if (!model.ok()) throw std::runtime_error("golden: " + model.status().message());
  const Status fitted = model.value()->fit(target, FitOptions{}, nullptr);
  if (!fitted.ok()) throw std::runtime_error("golden: " + fitted.message());
  return encode_blob(*model.value());
}

std::string golden_path(const GoldenCase& c) { return std::string(SPHC_SOURCE_DIR) + "/tests/golden/" + c.name + ".sphc"; }

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

bool update_golden_requested() {
  const char* v = std::getenv("SPHC_UPDATE_GOLDEN");
  return v != nullptr && std::string(v) == "1";
}

std::vector<uint8_t> with_fixed_crc(std::vector<uint8_t> bytes) {
  const size_t at = bytes.size() - 4;
  const uint32_t c = format::crc32(std::span<const uint8_t>(bytes).first(at));
  for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<uint8_t>(c >> (8 * i));
  return bytes;
}

}  // namespace sphc::test
