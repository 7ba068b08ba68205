// Simulated EM tracker (see em_sensor.hpp).
#include "ogpoe/ctr/em_sensor.hpp"

#include <cmath>

namespace ogpoe::ctr {
namespace {
std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) noexcept {
  return (x << k) | (x >> (64 - k));
}
}  // namespace

Rng::Rng(std::uint64_t seed) noexcept {
  for (std::uint64_t& s : s_) s = splitmix64(seed);
}

std::uint64_t Rng::next() noexcept {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() noexcept {
  return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
}

double Rng::normal() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  constexpr double kTwoPi = 6.283185307179586;
  spare_ = r * std::sin(kTwoPi * u2);
  has_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

EmSensor::EmSensor(const EmSensorParams& params) noexcept
    : params_(params),
      rng_(params.seed),
      period_us_(static_cast<std::uint64_t>(std::llround(1e6 / params.rate_hz))) {}

bool EmSensor::due(std::uint64_t t_us) noexcept {
  if (!started_) {
    started_ = true;
    next_due_us_ = t_us + period_us_;
    return true;
  }
  if (t_us < next_due_us_) return false;
  // Frames keep their own clock: a late poll does not shift the schedule.
  while (next_due_us_ <= t_us) next_due_us_ += period_us_;
  return true;
}

EmMeasurement EmSensor::measure(std::uint64_t t_us, const Vec3& true_tip_m) noexcept {
  const double sigma = params_.rms_error_m / std::sqrt(3.0);
  EmMeasurement m;
  m.timestamp_us = t_us;
  m.frame = frame_++;
  m.position_m = true_tip_m + sigma * Vec3(rng_.normal(), rng_.normal(), rng_.normal());
  return m;
}

}  // namespace ogpoe::ctr
