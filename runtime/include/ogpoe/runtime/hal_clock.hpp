// hal::Clock (hal/include/ogpoe/hal/clock.hpp) as the loop's LoopClock, so the RT loop runs on the
// HAL's LinuxClock on the robot and on the HAL's ManualClock (or the simulation's clock) in
// lock-step. RT-safe, allocates never.
#pragma once

#include <cstdint>

#include "ogpoe/hal/clock.hpp"
#include "ogpoe/runtime/clock.hpp"

namespace ogpoe::runtime {

class HalLoopClock final : public LoopClock {
 public:
  explicit HalLoopClock(hal::Clock& clock) noexcept : clock_(clock) {}
  std::int64_t now_ns() noexcept override { return static_cast<std::int64_t>(clock_.now_ns()); }
  void sleep_until_ns(std::int64_t t_ns) noexcept override {
    // A failed sleep returns early; the loop then sees "now" before its deadline or an overrun,
    // both of which it handles. Count it for the operator.
    if (clock_.sleep_until_ns(t_ns < 0 ? 0U : static_cast<std::uint64_t>(t_ns)) ==
        hal::IoStatus::Error)
      ++sleep_errors_;
  }
  std::uint64_t sleep_errors() const noexcept { return sleep_errors_; }

 private:
  hal::Clock& clock_;
  std::uint64_t sleep_errors_ = 0;
};

}  // namespace ogpoe::runtime
