// Holds the robot between the HAL bring-up and the RT loop's first cycle.
//
// After bring-up nothing would cycle the bus while the runtime sets itself up (threads,
// mlockall of the whole process, which can take hundreds of milliseconds): the drives would see
// no SYNC and the master no TPDO, and the first RT cycle would find a PDO timeout or a joint
// state older than the stale limit. HoldKeepaliveIo wraps the real RobotIo: start() runs a
// helper thread that reads and writes `hold` once per period, and the RT loop's first read()
// stops it and takes over. Not on the RT path except for that first read (a thread join, once).
#pragma once

#include <time.h>

#include <atomic>
#include <cstdint>
#include <thread>

#include "ogpoe/runtime/io.hpp"

namespace ogpoe::runtime {

class HoldKeepaliveIo final : public RobotIo {
 public:
  explicit HoldKeepaliveIo(RobotIo& io) noexcept : io_(io) {}
  ~HoldKeepaliveIo() override { stop(); }
  HoldKeepaliveIo(const HoldKeepaliveIo&) = delete;
  HoldKeepaliveIo& operator=(const HoldKeepaliveIo&) = delete;

  /// Init-only: starts holding `hold` every `period_ns` until the first read() (or stop()).
  void start(const JointCommand& hold, std::int64_t period_ns) {
    hold_ = hold;
    stop_.store(false);
    thread_ = std::thread([this, period_ns] {
      std::int64_t next = now_ns();
      while (!stop_.load(std::memory_order_acquire)) {
        JointState j{};
        TrackerSample t{};
        io_.read(j, t);
        io_.write(hold_);
        next += period_ns;
        // Short slices: the hand-over to the RT loop waits at most this long.
        while (!stop_.load(std::memory_order_acquire) && now_ns() < next) {
          timespec ts{0, 50000};
          nanosleep(&ts, nullptr);
        }
      }
    });
  }
  void stop() noexcept {
    stop_.store(true, std::memory_order_release);
    if (thread_.joinable()) thread_.join();
  }

  IoResult read(JointState& joints, TrackerSample& tracker) noexcept override {
    if (thread_.joinable()) stop();  // first cycle only
    return io_.read(joints, tracker);
  }
  IoResult write(const JointCommand& command) noexcept override { return io_.write(command); }
  void describe_fault(char* out, std::size_t size) const noexcept override {
    io_.describe_fault(out, size);
  }

 private:
  static std::int64_t now_ns() noexcept {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  }

  RobotIo& io_;
  JointCommand hold_{};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace ogpoe::runtime
