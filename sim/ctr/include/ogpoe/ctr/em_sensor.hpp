// Simulated electromagnetic tracker (NDI Aurora class) measuring the tip position.
//
// Accuracy: NDI specifies 0.48 mm RMS position accuracy for a 6-DOF sensor in the Planar Field
// Generator's cube volume (Aurora V2/V3 technical specifications). We model the error as zero-mean
// isotropic Gaussian noise with per-axis sigma = 0.48 mm / sqrt(3), so that the RMS of the 3-D
// error magnitude is 0.48 mm. Rate: the Aurora reports at 40 Hz. Deterministic for a given seed
// (own generator: results do not depend on the standard library's distributions).
#pragma once

#include <cstdint>

#include "ogpoe/ctr/design.hpp"

namespace ogpoe::ctr {

struct EmSensorParams {
  double rate_hz = 40.0;
  double rms_error_m = 0.48e-3;  ///< RMS of the 3-D position error magnitude
  std::uint64_t seed = 0x0C7A0A0BA5EDull;
};

struct EmMeasurement {
  std::uint64_t timestamp_us = 0;
  std::uint32_t frame = 0;  ///< running frame number, as the tracker reports it
  Vec3 position_m = Vec3::Zero();
};

/// xoshiro256** (Blackman & Vigna) seeded by splitmix64, plus Box-Muller normals.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) noexcept;
  std::uint64_t next() noexcept;
  double uniform() noexcept;  ///< [0, 1)
  double normal() noexcept;   ///< standard normal

 private:
  std::uint64_t s_[4] = {};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

class EmSensor {
 public:
  explicit EmSensor(const EmSensorParams& params = {}) noexcept;
  /// Sample period in microseconds (25000 at 40 Hz).
  std::uint64_t period_us() const noexcept { return period_us_; }
  /// Whether a new frame is due at time t (frames at t0, t0 + period, ... after the first call).
  bool due(std::uint64_t t_us) noexcept;
  /// A measurement of the true tip at time t (does not check `due`).
  EmMeasurement measure(std::uint64_t t_us, const Vec3& true_tip_m) noexcept;
  const EmSensorParams& params() const noexcept { return params_; }

 private:
  EmSensorParams params_;
  Rng rng_;
  std::uint64_t period_us_;
  std::uint64_t next_due_us_ = 0;
  bool started_ = false;
  std::uint32_t frame_ = 0;
};

}  // namespace ogpoe::ctr
