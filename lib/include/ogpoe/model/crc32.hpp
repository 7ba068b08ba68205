// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), bitwise: no table, no heap. Used to
// check serialised models before any byte of them is trusted.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ogpoe {

inline std::uint32_t crc32(const std::uint8_t* data, std::size_t size,
                           std::uint32_t crc = 0) noexcept {
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

}  // namespace ogpoe
