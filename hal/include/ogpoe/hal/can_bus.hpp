// A classic-CAN bus seen by the RT loop: fixed-size frames with edge timestamps, non-blocking
// send/receive, decoded controller state. No file descriptor ever leaks through this interface
// (AP_HAL::CANIface, CANopenNode CO_driver.h).
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/io_status.hpp"

namespace ogpoe::hal {

/// One classic CAN 2.0 frame (8 data bytes max). Trivially copyable, 24 bytes.
struct CanFrame {
  static constexpr std::size_t kMaxDataLen = 8;
  static constexpr std::uint8_t kFlagExtended = 0x1;  ///< 29-bit identifier
  static constexpr std::uint8_t kFlagRtr = 0x2;       ///< remote transmission request

  std::uint32_t id = 0;    ///< 11-bit (standard) or 29-bit (extended) identifier
  std::uint8_t len = 0;    ///< data length 0..8 (DLC)
  std::uint8_t flags = 0;  ///< kFlag* bits
  std::uint8_t data[kMaxDataLen] = {};
  /// Monotonic time [ns] at the edge: the kernel's receive timestamp for SocketCAN, the
  /// delivery time for the simulated bus; set by send() for transmitted frames.
  std::uint64_t timestamp_ns = 0;

  bool extended() const noexcept { return (flags & kFlagExtended) != 0; }
  bool rtr() const noexcept { return (flags & kFlagRtr) != 0; }
};

/// Fault-confinement state of the local controller (ISO 11898-1 §12.1.4).
enum class CanBusState : std::uint8_t {
  ErrorActive,   ///< normal operation
  ErrorWarning,  ///< an error counter passed 96
  ErrorPassive,  ///< an error counter passed 127: may no longer send active error flags
  BusOff,        ///< TEC passed 255: the controller no longer takes part in bus traffic
};

constexpr const char* to_string(CanBusState s) noexcept {
  switch (s) {
    case CanBusState::ErrorActive:
      return "error-active";
    case CanBusState::ErrorWarning:
      return "error-warning";
    case CanBusState::ErrorPassive:
      return "error-passive";
    case CanBusState::BusOff:
      return "bus-off";
  }
  return "unknown";
}

/// Bits of CanBusStatus::last_error (one per Linux CAN_ERR_* class, same meaning).
namespace can_error {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArbitration = 0x002;
inline constexpr std::uint32_t kController = 0x004;  ///< see CanBusStatus::controller
inline constexpr std::uint32_t kProtocol = 0x008;
inline constexpr std::uint32_t kTransceiver = 0x010;
inline constexpr std::uint32_t kNoAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
}  // namespace can_error

/// Latest decoded controller condition.
struct CanBusStatus {
  CanBusState state = CanBusState::ErrorActive;
  std::uint32_t last_error = 0;     ///< can_error::k* bits of the most recent error frame
  std::uint8_t controller = 0;      ///< CAN_ERR_CRTL_* byte (data[1]) of that frame
  std::uint8_t protocol = 0;        ///< CAN_ERR_PROT_* type byte (data[2]) of that frame
  std::uint8_t tx_error_count = 0;  ///< TEC (data[6]) when the driver reports it
  std::uint8_t rx_error_count = 0;  ///< REC (data[7]) when the driver reports it
  std::uint64_t last_error_ns = 0;  ///< edge timestamp of that frame [ns]; 0 = none yet
};

/// A CAN interface. Implementations: hal/linux (SocketCAN), hal/sim (in-process bus), hal/null.
/// Implementation-specific configuration (interface name, filters, capacities) happens in the
/// concrete class's init(); these methods never allocate, never block and are RT-safe. One
/// thread uses an instance at a time (no internal locking, like libcanard).
class CanBus {
 public:
  virtual ~CanBus() = default;

  /// Queues one frame. Ok: accepted; WouldBlock: TX queue full (EAGAIN/ENOBUFS), counted in
  /// tx_would_block, retry later; Error: bus-off, not initialised or a hard failure (tx_errors).
  virtual IoStatus send(const CanFrame& frame) noexcept = 0;

  /// Takes the oldest received data frame. Controller error frames are consumed here too but
  /// are not returned: they update status() and the counters. WouldBlock: nothing pending.
  virtual IoStatus receive(CanFrame& out) noexcept = 0;

  /// Decoded controller state and the cause of the latest error frame.
  virtual CanBusStatus status() const noexcept = 0;

  virtual const CanCounters& counters() const noexcept = 0;
};

}  // namespace ogpoe::hal
