// IEEE 754 binary16 conversion with round-to-nearest-even, independent of any image library.
#pragma once

#include <cstdint>

namespace sphc {

uint16_t float_to_half(float f);
float half_to_float(uint16_t h);

}  // namespace sphc
