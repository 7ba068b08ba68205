// The serialisation wire format: explicit fields, fixed-width little-endian integers, IEEE-754
// binary64 doubles as their little-endian bit pattern, no padding. The same bytes on every target
// (x86-64, aarch64, Cortex-M7), whatever its struct layout or the width of `long`
// (docs/model.md, "Serialisation"). Readers check bounds and validate every enum and flag.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace ogpoe {
namespace wire {

static_assert(sizeof(double) == 8, "the wire format stores IEEE-754 binary64");

/// Appends fields to a buffer; with buf == nullptr it only counts (serialized_size()).
struct Writer {
  std::uint8_t* buf;
  std::size_t pos;

  /// The low `bytes` bytes of v, least significant first.
  void le(std::uint64_t v, int bytes) noexcept {
    if (buf != nullptr)
      for (int i = 0; i < bytes; ++i)
        buf[pos + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
    pos += static_cast<std::size_t>(bytes);
  }
  void u64(std::uint64_t v) noexcept { le(v, 8); }
  void u32(std::uint32_t v) noexcept { le(v, 4); }
  void u8(std::uint8_t v) noexcept {
    if (buf != nullptr) buf[pos] = v;
    pos += 1;
  }
  void i32(std::int32_t v) noexcept { u32(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) noexcept { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) noexcept {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    u64(bits);
  }
  void flag(bool v) noexcept { u8(v ? 1 : 0); }
};

/// Reads fields back with bounds checks; any failure (short buffer, a flag other than 0/1, an
/// enum out of range, a non-finite double where one must be finite) clears `ok` and reads zeros.
struct Reader {
  const std::uint8_t* buf;
  std::size_t size;
  std::size_t pos;
  bool ok;

  bool take(std::size_t n) noexcept {
    if (!ok || pos > size || size - pos < n) {
      ok = false;
      return false;
    }
    return true;
  }
  /// `bytes` bytes, least significant first (0 on a short buffer).
  std::uint64_t le(int bytes) noexcept {
    if (!take(static_cast<std::size_t>(bytes))) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i)
      v |= static_cast<std::uint64_t>(buf[pos + static_cast<std::size_t>(i)]) << (8 * i);
    pos += static_cast<std::size_t>(bytes);
    return v;
  }
  std::uint64_t u64() noexcept { return le(8); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(le(4)); }
  std::uint8_t u8() noexcept {
    if (!take(1)) return 0;
    return buf[pos++];
  }
  std::int32_t i32() noexcept { return static_cast<std::int32_t>(u32()); }
  std::int64_t i64() noexcept { return static_cast<std::int64_t>(u64()); }
  /// A double; `finite` demands a finite value (most fields), otherwise +-inf is allowed (bounds
  /// such as an unbounded lengthscale) but NaN never is.
  double f64(bool finite = true) noexcept {
    const std::uint64_t bits = u64();
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isnan(v) || (finite && !std::isfinite(v))) fail();
    return ok ? v : 0.0;
  }
  bool flag() noexcept {
    const std::uint8_t v = u8();
    if (v > 1) fail();
    return ok && v == 1;
  }
  /// An enum stored as one byte, valid in [0, count).
  int enumeration(int count) noexcept {
    const std::uint8_t v = u8();
    if (v >= count) fail();
    return ok ? v : 0;
  }
  void fail() noexcept { ok = false; }
};

}  // namespace wire
}  // namespace ogpoe
