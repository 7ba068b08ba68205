// Status values and error counters shared by every HAL interface (AP_HAL tri-state, libcanard
// counters): I/O never throws and never blocks after init(); every failure is a value plus a
// monotonic counter that the HAL never decrements.
#pragma once

#include <cstdint>

namespace ogpoe::hal {

/// Outcome of one non-blocking HAL call.
enum class IoStatus : std::uint8_t {
  Ok,          ///< the operation completed (a frame/byte was moved)
  WouldBlock,  ///< nothing to read, or no room to write right now; try again next cycle
  Error,       ///< the device failed (closed, bus-off, not initialised); see the counters
};

constexpr const char* to_string(IoStatus s) noexcept {
  switch (s) {
    case IoStatus::Ok:
      return "ok";
    case IoStatus::WouldBlock:
      return "would block";
    case IoStatus::Error:
      return "error";
  }
  return "unknown";
}

/// Monotonic counters of one CAN interface. Only ever incremented (wrap after 2^64 events).
struct CanCounters {
  std::uint64_t tx_frames = 0;            ///< frames accepted by send()
  std::uint64_t rx_frames = 0;            ///< data frames returned by receive()
  std::uint64_t tx_would_block = 0;       ///< send() refused: EAGAIN/ENOBUFS or a full TX ring
  std::uint64_t rx_overflow = 0;          ///< frames dropped because an RX ring was full
  std::uint64_t tx_errors = 0;            ///< hard write failures
  std::uint64_t rx_errors = 0;            ///< hard read failures, short or malformed frames
  std::uint64_t error_frames = 0;         ///< controller error frames received (any cause)
  std::uint64_t bus_off = 0;              ///< transitions into bus-off
  std::uint64_t error_passive = 0;        ///< transitions into error-passive
  std::uint64_t error_warning = 0;        ///< transitions into error-warning
  std::uint64_t controller_problems = 0;  ///< CAN_ERR_CRTL reports (overflow, passive, warning)
  std::uint64_t protocol_violations = 0;  ///< CAN_ERR_PROT reports (bit, form, stuff errors)
  std::uint64_t tx_timeouts = 0;          ///< CAN_ERR_TX_TIMEOUT reports
  std::uint64_t lost_arbitration = 0;     ///< CAN_ERR_LOSTARB reports
  std::uint64_t no_ack = 0;               ///< CAN_ERR_ACK reports
  std::uint64_t restarts = 0;             ///< CAN_ERR_RESTARTED reports (controller left bus-off)
};

/// Monotonic counters of one serial port.
struct SerialCounters {
  std::uint64_t tx_bytes = 0;
  std::uint64_t rx_bytes = 0;
  std::uint64_t tx_would_block = 0;  ///< write() made no progress (EAGAIN or full ring)
  std::uint64_t rx_overflow = 0;     ///< bytes dropped because a ring was full (sim only)
  std::uint64_t tx_errors = 0;       ///< hard write failures
  std::uint64_t rx_errors = 0;       ///< hard read failures (EIO, hang-up)
};

}  // namespace ogpoe::hal
