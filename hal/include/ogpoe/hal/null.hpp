// Null HAL (AP_HAL_Empty, CANopenNode's blank driver): compiles anywhere, moves nothing, and
// proves the interfaces are complete. Useful as a placeholder device in tests and dry runs.
#pragma once

#include "ogpoe/hal/can_bus.hpp"
#include "ogpoe/hal/clock.hpp"
#include "ogpoe/hal/serial_port.hpp"

namespace ogpoe::hal {

/// Accepts every frame (counted) and never receives one.
class NullCanBus final : public CanBus {
 public:
  IoStatus send(const CanFrame&) noexcept override {
    ++counters_.tx_frames;
    return IoStatus::Ok;
  }
  IoStatus receive(CanFrame&) noexcept override { return IoStatus::WouldBlock; }
  CanBusStatus status() const noexcept override { return {}; }
  const CanCounters& counters() const noexcept override { return counters_; }

 private:
  CanCounters counters_{};
};

/// Swallows writes (counted) and never has input.
class NullSerialPort final : public SerialPort {
 public:
  explicit NullSerialPort(std::uint32_t baud = 115200) noexcept : baud_(baud) {}
  IoStatus write(const std::uint8_t*, std::size_t len, std::size_t& written) noexcept override {
    written = len;
    counters_.tx_bytes += len;
    return IoStatus::Ok;
  }
  IoStatus read(std::uint8_t*, std::size_t, SerialChunk& chunk) noexcept override {
    chunk = {};
    return IoStatus::WouldBlock;
  }
  std::uint32_t baud() const noexcept override { return baud_; }
  const SerialCounters& counters() const noexcept override { return counters_; }

 private:
  std::uint32_t baud_;
  SerialCounters counters_{};
};

/// A clock frozen at a settable instant; sleep_until_ns() jumps to the deadline.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::uint64_t start_ns = 0) noexcept : now_ns_(start_ns) {}
  std::uint64_t now_ns() const noexcept override { return now_ns_; }
  IoStatus sleep_until_ns(std::uint64_t deadline_ns) noexcept override {
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
    return IoStatus::Ok;
  }
  /// Advances time [ns] (the simulation's tick).
  void advance_ns(std::uint64_t dt_ns) noexcept { now_ns_ += dt_ns; }
  void set_ns(std::uint64_t t_ns) noexcept {
    if (t_ns > now_ns_) now_ns_ = t_ns;
  }

 private:
  std::uint64_t now_ns_;
};

}  // namespace ogpoe::hal
