// A small simulated robot behind RobotIo, for the runtime's tests, demo and latency benchmark
// (not a HAL: the HAL's simulated CiA 402 drives and tracker live in hal/ and sim/).
// Joints follow the commanded positions with a first-order lag; the "tracker" reports a smooth
// nonlinear function of the joints at its own rate, with edge timestamps from the loop clock.
// Faults can be injected: tracker dropout (stale), I/O errors. RT-safe, allocates never.
#pragma once

#include <cmath>
#include <cstdint>

#include "ogpoe/runtime/clock.hpp"
#include "ogpoe/runtime/io.hpp"

namespace ogpoe::runtime {

class LoopbackPlant final : public RobotIo {
 public:
  LoopbackPlant(LoopClock& clock, int joints, const double* home, double lag_s = 0.005,
                std::int64_t tracker_period_ns = 2500000) noexcept
      : clock_(clock), joints_(joints), lag_s_(lag_s), tracker_period_ns_(tracker_period_ns) {
    for (int j = 0; j < kMaxJoints; ++j) q_[j] = target_[j] = j < joints ? home[j] : 0.0;
    last_ns_ = clock_.now_ns();
    next_frame_ns_ = last_ns_;
  }

  /// Tip position [m] for joints q: affine part plus a mild nonlinearity.
  static void forward(const double* q, int n, double* p) noexcept {
    p[0] = 0.10 + 0.8 * q[0] + (n > 3 ? 0.01 * std::sin(q[3]) : 0.0);
    p[1] = 0.02 + 0.5 * (n > 1 ? q[1] : 0.0) + (n > 4 ? 0.01 * std::cos(q[4]) : 0.0);
    p[2] = 0.05 + 0.9 * (n > 2 ? q[2] : 0.0) + (n > 5 ? 0.005 * q[5] : 0.0);
  }

  IoResult read(JointState& js, TrackerSample& ts) noexcept override {
    const std::int64_t now = clock_.now_ns();
    advance(now);
    ++reads_;
    if (fail_reads_) return IoResult::Error;
    for (int j = 0; j < kMaxJoints; ++j) js.position[j] = q_[j];
    js.timestamp_ns = now;
    js.valid = true;
    if (reads_ <= invalid_reads_) {
      for (int j = 0; j < kMaxJoints; ++j) js.position[j] = 0.0;
      js.valid = false;
    }
    history_[history_head_ % kHistory] = Pose{now, {}};
    for (int j = 0; j < kMaxJoints; ++j) history_[history_head_ % kHistory].q[j] = q_[j];
    ++history_head_;
    if (tracker_enabled_ && now >= next_frame_ns_) {
      forward(latency_ns_ > 0 ? pose_at(now - latency_ns_) : q_, joints_, tracker_.position_m);
      tracker_.timestamp_ns = now;
      tracker_.frame = frame_++;
      tracker_.valid = true;
      next_frame_ns_ += tracker_period_ns_;
      if (next_frame_ns_ <= now) next_frame_ns_ = now + tracker_period_ns_;
    }
    ts = tracker_;
    return IoResult::Ok;
  }

  IoResult write(const JointCommand& c) noexcept override {
    ++writes_;
    if (fail_writes_) return IoResult::Error;
    if (c.no_target) ++no_target_writes_;
    if (!c.no_target)
      for (int j = 0; j < joints_; ++j) target_[j] = c.position[j];
    last_command_ = c;
    return IoResult::Ok;
  }

  void set_tracker_enabled(bool on) noexcept { tracker_enabled_ = on; }
  /// The tracker's latency: a frame stamped at t shows the tip at the joints of t - latency
  /// (the newest read at or before then; at most kHistory reads back).
  void set_tracker_latency_ns(std::int64_t ns) noexcept { latency_ns_ = ns; }
  void set_fail_reads(bool on) noexcept { fail_reads_ = on; }
  void set_fail_writes(bool on) noexcept { fail_writes_ = on; }
  const JointCommand& last_command() const noexcept { return last_command_; }
  double joint(int j) const noexcept { return q_[j]; }
  std::uint64_t reads() const noexcept { return reads_; }
  std::uint64_t writes() const noexcept { return writes_; }
  std::uint64_t no_target_writes() const noexcept { return no_target_writes_; }
  /// Joint states read as not valid for the first `n` reads (a drive still coming up); their
  /// positions are zeros, as an uninitialised state's may be.
  void set_invalid_reads(std::uint64_t n) noexcept { invalid_reads_ = n; }

 private:
  void advance(std::int64_t now) noexcept {
    const double dt = static_cast<double>(now - last_ns_) * 1e-9;
    last_ns_ = now;
    if (dt <= 0) return;
    const double a = lag_s_ > 0 ? 1.0 - std::exp(-dt / lag_s_) : 1.0;
    for (int j = 0; j < joints_; ++j) q_[j] += a * (target_[j] - q_[j]);
  }

  LoopClock& clock_;
  int joints_;
  double lag_s_;
  std::int64_t tracker_period_ns_;
  double q_[kMaxJoints] = {};
  double target_[kMaxJoints] = {};
  std::int64_t last_ns_ = 0;
  std::int64_t next_frame_ns_ = 0;
  std::uint32_t frame_ = 0;
  TrackerSample tracker_{};
  JointCommand last_command_{};
  struct Pose {
    std::int64_t t_ns;
    double q[kMaxJoints];
  };
  static constexpr std::size_t kHistory = 256;
  const double* pose_at(std::int64_t t_ns) const noexcept {
    const std::size_t n = history_head_ < kHistory ? history_head_ : kHistory;
    const double* q = q_;
    for (std::size_t k = 1; k <= n; ++k) {
      const Pose& p = history_[(history_head_ - k) % kHistory];
      q = p.q;
      if (p.t_ns <= t_ns) break;
    }
    return q;
  }
  Pose history_[kHistory] = {};
  std::size_t history_head_ = 0;
  std::int64_t latency_ns_ = 0;
  bool tracker_enabled_ = true;
  bool fail_reads_ = false;
  bool fail_writes_ = false;
  std::uint64_t invalid_reads_ = 0;
  std::uint64_t no_target_writes_ = 0;
  std::uint64_t reads_ = 0;
  std::uint64_t writes_ = 0;
};

}  // namespace ogpoe::runtime
