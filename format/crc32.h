#pragma once

#include <cstdint>
#include <span>

namespace sphc::format {

// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), as used by zlib and PNG.
uint32_t crc32(std::span<const uint8_t> bytes);

}  // namespace sphc::format
