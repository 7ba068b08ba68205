// A byte-stream port (the tracker's RS-232/USB line). Non-blocking reads and writes with an edge
// timestamp per read, and the baud rate so callers can bound when bytes started arriving
// (AP_HAL UARTDriver::receive_time_constraint_us).
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/io_status.hpp"

namespace ogpoe::hal {

/// Result of one read(): how many bytes and when the read returned them.
struct SerialChunk {
  std::size_t bytes = 0;
  /// Monotonic time [ns] when the bytes were taken from the device (after the last byte
  /// arrived). The first byte arrived no earlier than
  /// timestamp_ns - bytes * 10 bits * 1e9 / baud (8N1 framing).
  std::uint64_t timestamp_ns = 0;
};

/// A serial port. Implementations: hal/linux (termios, pty), hal/sim (in-process pair),
/// hal/null. Configuration (device path, baud, raw mode) happens in the concrete init(); these
/// methods never allocate, never block and are RT-safe for one thread at a time.
class SerialPort {
 public:
  virtual ~SerialPort() = default;

  /// Writes up to len bytes; `written` gets how many were taken (may be fewer than len).
  /// Ok: at least one byte (or len == 0); WouldBlock: none fitted; Error: hard failure.
  virtual IoStatus write(const std::uint8_t* data, std::size_t len,
                         std::size_t& written) noexcept = 0;

  /// Reads up to capacity bytes into out. Ok: chunk.bytes >= 1; WouldBlock: nothing pending.
  virtual IoStatus read(std::uint8_t* out, std::size_t capacity, SerialChunk& chunk) noexcept = 0;

  /// Line rate [bit/s], for arrival-time bounds and timeouts.
  virtual std::uint32_t baud() const noexcept = 0;

  virtual const SerialCounters& counters() const noexcept = 0;
};

/// Earliest time [ns] the first byte of a chunk can have started arriving (8N1: 10 bits/byte).
constexpr std::uint64_t earliest_arrival_ns(const SerialChunk& c, std::uint32_t baud) noexcept {
  if (baud == 0) return c.timestamp_ns;
  const std::uint64_t span_ns = static_cast<std::uint64_t>(c.bytes) * 10ULL * 1000000000ULL / baud;
  return span_ns > c.timestamp_ns ? 0 : c.timestamp_ns - span_ns;
}

}  // namespace ogpoe::hal
