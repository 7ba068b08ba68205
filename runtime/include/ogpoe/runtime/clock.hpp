// The loop's clock: "now" and "sleep until an absolute time". The RT loop reaches time only through
// this interface, so the same loop code runs in wall-clock real time (MonotonicClock) and in
// lock-step simulated time (SimulatedClock), where a sleep advances time instantly.
// When hal::Clock lands, an adapter maps it onto this interface.
#pragma once

#include <cstdint>

namespace ogpoe::runtime {

class LoopClock {
 public:
  virtual ~LoopClock() = default;
  /// Monotonic time [ns]. RT-safe.
  virtual std::int64_t now_ns() noexcept = 0;
  /// Returns at or after the absolute time t_ns [ns]. RT-safe (the only blocking call of the loop).
  virtual void sleep_until_ns(std::int64_t t_ns) noexcept = 0;
};

/// CLOCK_MONOTONIC and clock_nanosleep(TIMER_ABSTIME): absolute deadlines do not drift, and an
/// interrupted sleep (EINTR from a signal) is resumed with the same deadline.
class MonotonicClock final : public LoopClock {
 public:
  std::int64_t now_ns() noexcept override;
  void sleep_until_ns(std::int64_t t_ns) noexcept override;
};

/// Simulated time for lock-step runs: sleep_until_ns jumps to the deadline (and calls the optional
/// advance hook, e.g. to step a simulated plant to that time). Single-threaded use.
class SimulatedClock final : public LoopClock {
 public:
  using AdvanceHook = void (*)(void* context, std::int64_t t_ns) noexcept;
  explicit SimulatedClock(std::int64_t start_ns = 0) noexcept : now_(start_ns) {}
  std::int64_t now_ns() noexcept override { return now_; }
  void sleep_until_ns(std::int64_t t_ns) noexcept override {
    if (t_ns > now_) now_ = t_ns;
    if (hook_ != nullptr) hook_(hook_context_, now_);
  }
  /// Moves time forward without a sleep (tests: simulate a slow stage or an overrun).
  void advance_ns(std::int64_t dt_ns) noexcept { now_ += dt_ns; }
  void set_advance_hook(AdvanceHook hook, void* context) noexcept {
    hook_ = hook;
    hook_context_ = context;
  }

 private:
  std::int64_t now_;
  AdvanceHook hook_ = nullptr;
  void* hook_context_ = nullptr;
};

}  // namespace ogpoe::runtime
