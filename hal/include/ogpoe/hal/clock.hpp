// Monotonic time source. The RT loop and every protocol state machine take time from here, so
// the simulation can own the clock (PX4 sensor_simulator, AP_HAL_SITL) and tests are
// deterministic.
#pragma once

#include <cstdint>

#include "ogpoe/hal/io_status.hpp"

namespace ogpoe::hal {

/// A monotonic nanosecond clock.
/// Context: any thread. Allocates: never.
class Clock {
 public:
  virtual ~Clock() = default;

  /// Monotonic time [ns]; never decreases. The epoch is unspecified (CLOCK_MONOTONIC on Linux,
  /// zero at construction in simulation). Cost: one clock_gettime (vDSO) or a load.
  virtual std::uint64_t now_ns() const noexcept = 0;

  /// Blocks until now_ns() >= deadline_ns (Linux: clock_nanosleep TIMER_ABSTIME, EINTR retried).
  /// A simulated clock jumps to the deadline. Returns Ok, or Error if the OS call failed.
  virtual IoStatus sleep_until_ns(std::uint64_t deadline_ns) noexcept = 0;
};

}  // namespace ogpoe::hal
