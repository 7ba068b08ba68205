// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum of checkpoints and of the
// test learner's serialisation. Table built at compile time; O(n), allocates never.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace ogpoe::runtime {

namespace detail {
constexpr std::array<std::uint32_t, 256> make_crc32_table() noexcept {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();
}  // namespace detail

/// CRC of `size` bytes, continuing from `crc` (pass the previous result to chain buffers).
inline std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0) noexcept {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint32_t c = ~crc;
  for (std::size_t i = 0; i < size; ++i) c = detail::kCrc32Table[(c ^ p[i]) & 0xFFU] ^ (c >> 8);
  return ~c;
}

}  // namespace ogpoe::runtime
