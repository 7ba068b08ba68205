// In-process simulated CAN bus (AP_HAL_SITL CAN_Multicast in one process): every frame sent on
// one port is delivered, with the network clock's timestamp, into the fixed-capacity RX ring of
// every other attached port. Host-side simulation connects the CANopen master and the
// simulated drives through it. Fault injection: error frames (bus-off, error-passive, ...),
// a blocked TX path (ENOBUFS), dropped frames.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>

#include "ogpoe/hal/can_bus.hpp"
#include "ogpoe/hal/clock.hpp"

namespace ogpoe::hal {

class SimCanNetwork;

/// One node's view of a SimCanNetwork. Obtained from SimCanNetwork::attach().
class SimCanPort final : public CanBus {
 public:
  static constexpr std::size_t kRxCapacity = 256;  ///< frames buffered per port

  /// Delivers to all other ports. WouldBlock if TX is blocked by injection (tx_would_block);
  /// Error in bus-off. A full RX ring at a receiver drops the frame there (its rx_overflow).
  IoStatus send(const CanFrame& frame) noexcept override;
  IoStatus receive(CanFrame& out) noexcept override;
  CanBusStatus status() const noexcept override;
  const CanCounters& counters() const noexcept override { return counters_; }

  /// Frames waiting in this port's ring.
  std::size_t pending() const noexcept;

 private:
  friend class SimCanNetwork;
  bool push_rx(const CanFrame& f) noexcept;  // network lock held

  SimCanNetwork* net_ = nullptr;
  std::array<CanFrame, kRxCapacity> ring_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  CanBusStatus status_{};
  CanCounters counters_{};
  bool tx_blocked_ = false;
  bool attached_ = false;
};

/// The bus. Fixed maximum number of ports, no allocation. Thread-safe: one mutex per network,
/// so the simulated devices may run in another thread than the master. Not RT (the lock).
class SimCanNetwork {
 public:
  static constexpr std::size_t kMaxPorts = 16;

  /// `clock` stamps every delivered frame; must outlive the network.
  explicit SimCanNetwork(const Clock& clock) noexcept : clock_(clock) {}
  SimCanNetwork(const SimCanNetwork&) = delete;
  SimCanNetwork& operator=(const SimCanNetwork&) = delete;

  /// A fresh port, or nullptr when all kMaxPorts are taken. Context: init-only.
  SimCanPort* attach() noexcept;

  /// Delivers a controller error frame (Linux CAN_ERR_* layout, can_id including
  /// CAN_ERR_FLAG) to `port`'s status, as its controller would.
  void inject_error_frame(SimCanPort& port, std::uint32_t can_id,
                          const std::uint8_t (&data)[8]) noexcept;
  /// Shorthand: CAN_ERR_BUSOFF on `port` (the port refuses to send until restart()).
  void inject_bus_off(SimCanPort& port) noexcept;
  /// CAN_ERR_RESTARTED: the controller is back to error-active.
  void restart(SimCanPort& port) noexcept;
  /// Makes `port`'s send() return WouldBlock (a full qdisc: ENOBUFS).
  void set_tx_blocked(SimCanPort& port, bool blocked) noexcept;
  /// Drops the next `n` frames sent by anyone (lost on the wire).
  void drop_next(std::size_t n) noexcept;

  /// Total frames carried (for tests and logs).
  std::uint64_t frames_carried() const noexcept;

 private:
  friend class SimCanPort;
  IoStatus transmit(SimCanPort& from, const CanFrame& frame) noexcept;

  const Clock& clock_;
  mutable std::mutex mutex_;
  std::array<SimCanPort, kMaxPorts> ports_{};
  std::size_t used_ = 0;
  std::size_t drop_ = 0;
  std::uint64_t carried_ = 0;
};

}  // namespace ogpoe::hal
