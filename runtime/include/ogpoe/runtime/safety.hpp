// Safety post-processing, always applied after the application's command and before the write
// (after libfranka's spinControl order): finiteness, saturation to the joint limits, rate
// limiting, stale-tracker and stale-joint-state checks. Any violation yields a defined safe output
// -- hold the last accepted command -- and latches: from then on the filter only ever outputs the
// hold command. Saturation and rate violations can instead be clamped (LimitAction::Clamp,
// counted), for applications whose trajectories legitimately touch the limits.
// RT-safe: O(joints), allocates never.
#pragma once

#include <cmath>
#include <cstdint>

#include "ogpoe/runtime/io.hpp"
#include "ogpoe/runtime/state_machine.hpp"

namespace ogpoe::runtime {

enum class LimitAction : std::uint8_t { Fault, Clamp };

struct SafetyLimits {
  int joints = 0;
  double min_position[kMaxJoints] = {};      ///< [m] / [rad]
  double max_position[kMaxJoints] = {};      ///< [m] / [rad]
  double max_rate_per_s[kMaxJoints] = {};    ///< [m/s] / [rad/s]
  std::int64_t tracker_stale_ns = 50000000;  ///< tracker sample older than this -> fault
  /// false: the filter does not check the tracker (the RT loop's tracker_loss = hold policy
  /// holds and recovers instead, runtime.md).
  bool tracker_stale_faults = true;
  std::int64_t joint_stale_ns = 20000000;  ///< joint state older than this -> fault
  LimitAction saturation = LimitAction::Fault;
  LimitAction rate = LimitAction::Fault;
};

class SafetyFilter {
 public:
  explicit SafetyFilter(const SafetyLimits& limits) noexcept : limits_(limits) {}

  /// Checks `proposed`, writes the command to send into `out` (always safe to send) and returns
  /// Reason::None, or the fault reason of the first violation (then `out` is the hold command and
  /// the filter stays latched). dt_ns is the loop period (the rate limit is per cycle).
  Reason apply(const JointCommand& proposed, const JointState& measured,
               const TrackerSample& tracker, std::int64_t now_ns, std::int64_t dt_ns,
               JointCommand& out) noexcept {
    const int n = limits_.joints;
    if (!started_) {
      started_ = true;
      first_ns_ = now_ns;
    }
    // hold = where the robot is at the first *valid* joint state. Before it no position is known
    // (an invalid state's positions may be zeros): no target goes out, and the joint state turns
    // stale joint_stale_ns after the first cycle, as it would later.
    if (!armed_ && measured.valid) {
      for (int j = 0; j < n; ++j) hold_.position[j] = measured.position[j];
      hold_.no_target = false;
      armed_ = true;
      armed_ns_ = now_ns;
    }
    if (!armed_) {
      if (latched_ == Reason::None && now_ns - first_ns_ > limits_.joint_stale_ns)
        latched_ = Reason::JointStateStale;
      out = hold_;
      return latched_;
    }
    if (latched_ != Reason::None) {
      out = hold_;
      return latched_;
    }
    Reason r = Reason::None;
    JointCommand c = proposed;
    c.no_target = false;
    for (int j = 0; j < n && r == Reason::None; ++j)
      if (!std::isfinite(c.position[j])) r = Reason::NonFiniteCommand;
    for (int j = 0; j < n && r == Reason::None; ++j) {
      const double lo = limits_.min_position[j];
      const double hi = limits_.max_position[j];
      if (c.position[j] < lo || c.position[j] > hi) {
        if (limits_.saturation == LimitAction::Fault) {
          r = Reason::CommandOutOfLimits;
        } else {
          c.position[j] = c.position[j] < lo ? lo : hi;
          ++saturated_;
        }
      }
    }
    const double dt_s = static_cast<double>(dt_ns) * 1e-9;
    for (int j = 0; j < n && r == Reason::None; ++j) {
      const double step = limits_.max_rate_per_s[j] * dt_s;
      const double d = c.position[j] - hold_.position[j];
      if (std::fabs(d) > step) {
        if (limits_.rate == LimitAction::Fault) {
          r = Reason::RateLimitExceeded;
        } else {
          c.position[j] = hold_.position[j] + (d > 0 ? step : -step);
          ++rate_limited_;
        }
      }
    }
    if (r == Reason::None && limits_.tracker_stale_faults) {
      const std::int64_t t_ref = tracker.valid ? tracker.timestamp_ns : armed_ns_;
      if (now_ns - t_ref > limits_.tracker_stale_ns) r = Reason::TrackerStale;
    }
    if (r == Reason::None) {
      const std::int64_t t_ref = measured.valid ? measured.timestamp_ns : armed_ns_;
      if (now_ns - t_ref > limits_.joint_stale_ns) r = Reason::JointStateStale;
    }
    if (r != Reason::None) {
      latched_ = r;
      out = hold_;
      return r;
    }
    for (int j = n; j < kMaxJoints; ++j) c.position[j] = 0.0;
    hold_ = c;
    out = c;
    return Reason::None;
  }

  /// Latches a fault detected elsewhere (I/O error, ...): the filter outputs hold from now on.
  void latch(Reason r) noexcept {
    if (latched_ == Reason::None) latched_ = r;
  }
  Reason latched() const noexcept { return latched_; }
  /// When the filter first saw a valid joint state (0 = not armed).
  std::int64_t armed_ns() const noexcept { return armed_ns_; }
  /// The last accepted command; before the first valid joint state, one with no_target set.
  const JointCommand& hold_command() const noexcept { return hold_; }
  /// True once a valid joint state has given the hold position.
  bool armed() const noexcept { return armed_; }
  std::uint64_t saturated() const noexcept { return saturated_; }
  std::uint64_t rate_limited() const noexcept { return rate_limited_; }
  const SafetyLimits& limits() const noexcept { return limits_; }

 private:
  static JointCommand no_target_command() noexcept {
    JointCommand c{};
    c.no_target = true;
    return c;
  }
  SafetyLimits limits_;
  JointCommand hold_ = no_target_command();
  bool armed_ = false;
  bool started_ = false;
  std::int64_t first_ns_ = 0;
  std::int64_t armed_ns_ = 0;
  Reason latched_ = Reason::None;
  std::uint64_t saturated_ = 0;
  std::uint64_t rate_limited_ = 0;
};

}  // namespace ogpoe::runtime
