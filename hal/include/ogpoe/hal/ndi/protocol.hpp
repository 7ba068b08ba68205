// The subset of the NDI Combined API (Aurora / Polaris) used here, as pure functions and a
// streaming reply parser: command framing with CRC, ASCII replies "<text><CRC16 hex>\r",
// binary BX replies (start 0xA5C4, length, header CRC, body, body CRC) carrying per-handle
// quaternion + position [mm] + RMS error [mm] + port status + frame number.
// The CRC is the CRC-16 the NDI API guide specifies (polynomial 0x8005 reflected = 0xA001,
// initial value 0, no final XOR; i.e. CRC-16/ARC): "OKAY" -> A896, "RESET" -> BE6F.
// No OS, no allocation: shared by the client, the simulated tracker and the fuzzer.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ogpoe::hal::ndi {

/// CRC-16 of the NDI API over `len` bytes, continuing from `crc`. O(len), table-free.
std::uint16_t crc16(const std::uint8_t* data, std::size_t len, std::uint16_t crc = 0) noexcept;

inline constexpr std::uint8_t kBinaryStart0 = 0xC4;  ///< 0xA5C4, little endian on the wire
inline constexpr std::uint8_t kBinaryStart1 = 0xA5;
inline constexpr std::size_t kBinaryHeaderBytes = 6;  ///< start(2) length(2) header CRC(2)
inline constexpr std::size_t kMaxHandles = 8;
inline constexpr std::size_t kMaxBodyBytes = 1 + kMaxHandles * 42 + 2;  ///< BX 0001, 8 tools
inline constexpr std::size_t kMaxAsciiBytes = 255;

/// Handle status byte of a BX 0x0001 record.
enum class HandleStatus : std::uint8_t { Valid = 0x01, Missing = 0x02, Disabled = 0x04 };

/// Port status bits (32 bit, BX / TX), API guide "port status" table.
namespace port_status {
inline constexpr std::uint32_t kOccupied = 1U << 0;
inline constexpr std::uint32_t kInitialized = 1U << 4;
inline constexpr std::uint32_t kEnabled = 1U << 5;
inline constexpr std::uint32_t kOutOfVolume = 1U << 6;
inline constexpr std::uint32_t kPartiallyOutOfVolume = 1U << 7;
inline constexpr std::uint32_t kProcessingException = 1U << 12;
}  // namespace port_status

/// One handle's record in a BX reply (NDI native units: mm, unit quaternion q0 qx qy qz).
struct HandleRecord {
  std::uint8_t handle = 0;
  HandleStatus status = HandleStatus::Disabled;
  float q[4] = {1.0F, 0.0F, 0.0F, 0.0F};  ///< q0 (scalar), qx, qy, qz; valid only if Valid
  float position_mm[3] = {};              ///< valid only if Valid
  float rms_error_mm = 0.0F;              ///< RMS fit error; valid only if Valid
  std::uint32_t port_status = 0;          ///< absent (0) if Disabled
  std::uint32_t frame_number = 0;         ///< absent (0) if Disabled
};

/// A decoded BX 0x0001 body.
struct BxReply {
  std::uint8_t handle_count = 0;
  HandleRecord handles[kMaxHandles]{};
  std::uint16_t system_status = 0;
};

enum class BxError : std::uint8_t {
  Ok,
  TooShort,        ///< body ended inside a record
  TooManyHandles,  ///< more than kMaxHandles
  BadStatus,       ///< handle status not 1/2/4
  TrailingBytes,   ///< body longer than its records
  NonFinite,       ///< NaN/Inf in a transform
};
const char* to_string(BxError e) noexcept;

/// Decodes a BX body (CRC already checked by ReplyParser). Total: any input gives a result.
BxError decode_bx(const std::uint8_t* body, std::size_t len, BxReply& out) noexcept;

/// Encodes a full binary reply (header, header CRC, body, body CRC) into out.
/// Returns the byte count, or 0 if it does not fit in `capacity`.
std::size_t encode_bx(const BxReply& in, std::uint8_t* out, std::size_t capacity) noexcept;

/// "<text><CRC16 as 4 upper-case hex>\r". Returns the byte count, 0 if it does not fit.
std::size_t encode_ascii_reply(const char* text, std::uint8_t* out, std::size_t capacity) noexcept;

/// A command: "<name>:<args><CRC16 of name:args>\r" (the CRC-checked form). args may be "".
/// Returns the byte count, 0 if it does not fit.
std::size_t encode_command(const char* name, const char* args, std::uint8_t* out,
                           std::size_t capacity) noexcept;

/// Parses 4 hex digits; false if any is not a hex digit.
bool parse_hex(const char* s, std::size_t n, std::uint32_t& out) noexcept;

/// One complete reply taken from the byte stream.
struct Reply {
  enum class Kind : std::uint8_t { None, Ascii, Binary } kind = Kind::None;
  /// ASCII: text without CRC and CR (NUL terminated). Binary: the body (without CRCs).
  std::uint8_t data[kMaxBodyBytes + 1] = {};
  std::size_t len = 0;
  std::size_t wire_bytes = 0;      ///< bytes on the line incl. header/CRC/CR (for arrival bounds)
  bool is_error() const noexcept;  ///< ASCII "ERRORxx"
  std::uint8_t error_code() const noexcept;  ///< xx of "ERRORxx" (0 if not an error)
  bool is(const char* text) const noexcept;  ///< ASCII reply equals text
};

struct ParserCounters {
  std::uint64_t bytes_in = 0;
  std::uint64_t ascii_replies = 0;
  std::uint64_t binary_replies = 0;
  std::uint64_t crc_errors = 0;      ///< header, body or ASCII CRC mismatch
  std::uint64_t garbage_bytes = 0;   ///< bytes skipped while resynchronising
  std::uint64_t overflow_bytes = 0;  ///< bytes dropped because the buffer was full
};

/// Streaming reply parser with resynchronisation: after a CRC error or garbage it drops one
/// byte and rescans, so a valid reply that starts inside garbage is still found.
/// Fixed buffer; feed() and next() never allocate. Worst case per next(): O(buffer).
class ReplyParser {
 public:
  static constexpr std::size_t kBufferBytes = 2048;

  /// Appends bytes; returns how many were taken (the rest count as overflow_bytes).
  std::size_t feed(const std::uint8_t* data, std::size_t n) noexcept;
  /// Extracts the next complete, CRC-valid reply. False when none is complete yet.
  bool next(Reply& out) noexcept;
  void reset() noexcept {
    len_ = 0;
    suppress_ = 0;
  }
  std::size_t buffered() const noexcept { return len_; }
  const ParserCounters& counters() const noexcept { return counters_; }

 private:
  void drop(std::size_t n, bool garbage) noexcept;
  std::uint8_t buf_[kBufferBytes] = {};
  std::size_t len_ = 0;
  std::size_t suppress_ = 0;  // bytes of a failed reply still being rescanned (count once)
  ParserCounters counters_{};
};

}  // namespace ogpoe::hal::ndi
