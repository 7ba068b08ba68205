// SocketCAN (Linux) implementation of CanBus: one raw CAN socket on a named interface
// (can0, vcan0), set up like can-utils' candump: filters, error frames, kernel timestamps,
// a forced receive buffer. After init() only non-blocking read()/write() (recvmsg/send).
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/can_bus.hpp"

namespace ogpoe::hal {

/// One acceptance filter: a frame passes if (frame.id & mask) == (id & mask) and its
/// extended flag matches (CAN_EFF_FLAG is part of the compared bits, as in can_filter).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
};

struct SocketCanConfig {
  const char* interface = "can0";      ///< network interface name (IFNAMSIZ max)
  const CanFilter* filters = nullptr;  ///< nullptr/0: accept every data frame
  std::size_t filter_count = 0;        ///< at most kMaxFilters
  bool error_frames = true;            ///< subscribe to all error classes (CAN_RAW_ERR_FILTER)
  bool receive_own = false;            ///< CAN_RAW_RECV_OWN_MSGS (loopback of own frames)
  int rcvbuf_bytes = 262144;           ///< SO_RCVBUFFORCE, falling back to SO_RCVBUF; <=0 keeps
};

/// Linux raw CAN socket. Not copyable. One thread at a time.
class SocketCanBus final : public CanBus {
 public:
  static constexpr std::size_t kMaxFilters = 32;

  SocketCanBus() noexcept = default;
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  /// Opens and configures the socket. Context: init-only (system calls, may fail).
  /// Error if the interface does not exist, PF_CAN is unsupported by the kernel, or a socket
  /// option is rejected; errno_value() then holds the cause.
  IoStatus init(const SocketCanConfig& config) noexcept;
  void close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  /// errno of the last failed system call (0 if none).
  int errno_value() const noexcept { return last_errno_; }

  /// write() of one struct can_frame. EAGAIN/ENOBUFS -> WouldBlock (+tx_would_block).
  /// Error in bus-off (the frame would be lost) and on other write failures.
  IoStatus send(const CanFrame& frame) noexcept override;
  /// recvmsg() of one frame; error frames are decoded (decode_can_error_frame) and skipped.
  /// timestamp_ns: the kernel's receive timestamp (SO_TIMESTAMPNS, CLOCK_REALTIME) mapped onto
  /// CLOCK_MONOTONIC by the offset sampled at this call; read time if absent.
  IoStatus receive(CanFrame& out) noexcept override;
  CanBusStatus status() const noexcept override { return status_; }
  const CanCounters& counters() const noexcept override { return counters_; }

 private:
  int fd_ = -1;
  int last_errno_ = 0;
  CanBusStatus status_{};
  CanCounters counters_{};
};

}  // namespace ogpoe::hal
