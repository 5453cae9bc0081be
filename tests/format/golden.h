// The golden `cube` blobs of tests/golden/: how they are made (a fixed synthetic target fitted
// by the current encoder) and where they live. They freeze the format: a change that alters
// their bytes breaks old blobs, and must bump a version (SPEC.md) rather than the files.
// SPHC_UPDATE_GOLDEN=1 rewrites the files from the current encoder.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.h"
#include "format/model_kind.h"

namespace sphc::test {

struct GoldenCase {
  std::string name;  // file stem, e.g. "cube_s2_c3_f16"
  int channels;
  format::Precision precision;
};

inline constexpr int kGoldenFaceSize = 2;    // the model's face size
inline constexpr int kGoldenTargetSize = 4;  // the synthetic target's face size (2 x 2 texels per support)

std::vector<GoldenCase> golden_cases();
// The synthetic target's channel `channel` at direction d: low-order polynomials only, so the
// values do not depend on the math library.
double golden_function(const Vec3& d, int channel);
// Fits cube:size=2 to the synthetic target and encodes it.
std::vector<uint8_t> make_golden_blob(const GoldenCase& c);
std::string golden_path(const GoldenCase& c);
std::vector<uint8_t> read_bytes(const std::string& path);  // empty when the file is missing
void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes);
bool update_golden_requested();
// Rewrites the trailing checksum, so that a deliberately altered blob passes the CRC and reaches
// the check under test.
std::vector<uint8_t> with_fixed_crc(std::vector<uint8_t> bytes);

}  // namespace sphc::test
