// CLOCK_MONOTONIC clock for Linux targets (the RT loop's time base).
#pragma once

#include "ogpoe/hal/clock.hpp"

namespace ogpoe::hal {

/// CLOCK_MONOTONIC. now_ns(): one vDSO clock_gettime. sleep_until_ns(): clock_nanosleep with
/// TIMER_ABSTIME, retried on EINTR. Allocates: never. Any thread.
class LinuxClock final : public Clock {
 public:
  std::uint64_t now_ns() const noexcept override;
  IoStatus sleep_until_ns(std::uint64_t deadline_ns) noexcept override;
};

}  // namespace ogpoe::hal
