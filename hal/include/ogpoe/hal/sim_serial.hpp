// In-process simulated serial line: two endpoints joined by two fixed-capacity byte rings
// (one per direction), like a null-modem cable. The host-side simulation connects the tracker
// client and the simulated tracker through it. Optional fault injection: bytes flipped or
// dropped on the wire.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>

#include "ogpoe/hal/clock.hpp"
#include "ogpoe/hal/serial_port.hpp"

namespace ogpoe::hal {

class SimSerialLink;

/// One end of a SimSerialLink.
class SimSerialEnd final : public SerialPort {
 public:
  IoStatus write(const std::uint8_t* data, std::size_t len, std::size_t& written) noexcept override;
  IoStatus read(std::uint8_t* out, std::size_t capacity, SerialChunk& chunk) noexcept override;
  std::uint32_t baud() const noexcept override;
  const SerialCounters& counters() const noexcept override { return counters_; }

 private:
  friend class SimSerialLink;
  SimSerialLink* link_ = nullptr;
  int side_ = 0;
  SerialCounters counters_{};
};

/// The cable. Thread-safe (one mutex); allocation free.
class SimSerialLink {
 public:
  static constexpr std::size_t kCapacity = 4096;  ///< bytes buffered per direction

  SimSerialLink(const Clock& clock, std::uint32_t baud) noexcept;
  SimSerialLink(const SimSerialLink&) = delete;
  SimSerialLink& operator=(const SimSerialLink&) = delete;

  SimSerialEnd& a() noexcept { return ends_[0]; }
  SimSerialEnd& b() noexcept { return ends_[1]; }

  /// XORs the next byte written by `from` with `mask` (0 = off): a corrupted byte on the wire.
  void corrupt_next_byte(const SimSerialEnd& from, std::uint8_t mask) noexcept;
  /// Discards everything buffered in both directions.
  void clear() noexcept;

 private:
  friend class SimSerialEnd;
  struct Ring {
    std::array<std::uint8_t, kCapacity> bytes{};
    std::size_t head = 0;
    std::size_t count = 0;
    std::uint8_t corrupt_mask = 0;
  };
  const Clock& clock_;
  std::uint32_t baud_;
  mutable std::mutex mutex_;
  std::array<Ring, 2> rings_{};  // rings_[s]: bytes written by side s
  std::array<SimSerialEnd, 2> ends_{};
};

}  // namespace ogpoe::hal
