// Initialisation motions (the paper's start-up: N_init samples from small random joint motions
// around home, +-2.5 mm for translations and +-5 deg for rotations). The generator moves the
// command towards a random target at a bounded speed, holds it for a dwell time so the drives
// settle, signals "sample now", and picks the next target. Deterministic (seeded splitmix64).
// RT-safe: O(joints), allocates never.
#pragma once

#include <cmath>
#include <cstdint>

#include "ogpoe/runtime/io.hpp"

namespace ogpoe::runtime {

struct InitMotionConfig {
  int joints = 0;
  JointKind kind[kMaxJoints] = {};
  double home[kMaxJoints] = {};
  double translation_amplitude_m = 2.5e-3;
  double rotation_amplitude_rad = 5.0 * 3.14159265358979323846 / 180.0;
  double speed_per_s[kMaxJoints] = {};  ///< approach speed [m/s] / [rad/s]
  std::int64_t dwell_ns = 20000000;     ///< hold time at each target before sampling
  std::uint64_t seed = 1;
};

class InitMotion {
 public:
  explicit InitMotion(const InitMotionConfig& cfg) noexcept : cfg_(cfg), rng_(cfg.seed) {
    for (int j = 0; j < cfg_.joints; ++j) command_.position[j] = cfg_.home[j];
    pick_target();
  }

  /// Starts the motions from where the robot is (called with the measured joints on the first
  /// initialisation cycle, so the first command is continuous with the robot's position).
  void begin(const double* measured) noexcept {
    for (int j = 0; j < cfg_.joints; ++j) command_.position[j] = measured[j];
    held_ns_ = 0;
  }

  /// Advances one cycle of dt_ns; returns the command to propose.
  const JointCommand& step(std::int64_t dt_ns) noexcept {
    const double dt_s = static_cast<double>(dt_ns) * 1e-9;
    bool arrived = true;
    for (int j = 0; j < cfg_.joints; ++j) {
      const double d = target_.position[j] - command_.position[j];
      const double max_step = cfg_.speed_per_s[j] * dt_s;
      if (std::fabs(d) > max_step) {
        command_.position[j] += d > 0 ? max_step : -max_step;
        arrived = false;
      } else {
        command_.position[j] = target_.position[j];
      }
    }
    held_ns_ = arrived ? held_ns_ + dt_ns : 0;
    return command_;
  }
  /// True once the target has been held for the dwell time: the next tracker frame is a sample.
  bool settled() const noexcept { return held_ns_ >= cfg_.dwell_ns; }
  /// Called after a sample was taken at the current target.
  void next_target() noexcept {
    pick_target();
    held_ns_ = 0;
  }
  const JointCommand& target() const noexcept { return target_; }

  /// Uniform in [-1, 1) from splitmix64 (Steele et al., "Fast splittable PRNGs", OOPSLA 2014).
  double uniform_pm1() noexcept {
    rng_ += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = rng_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  }

 private:
  void pick_target() noexcept {
    for (int j = 0; j < cfg_.joints; ++j) {
      const double a = cfg_.kind[j] == JointKind::Translation ? cfg_.translation_amplitude_m
                                                              : cfg_.rotation_amplitude_rad;
      target_.position[j] = cfg_.home[j] + a * uniform_pm1();
    }
  }

  InitMotionConfig cfg_;
  std::uint64_t rng_;
  JointCommand command_{};
  JointCommand target_{};
  std::int64_t held_ns_ = 0;
};

}  // namespace ogpoe::runtime
