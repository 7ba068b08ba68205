// Shared pieces of the runtime tests: a configuration for the six-joint loopback plant and an
// application that follows a smooth trajectory (rate-limited) and predicts the tip with the model.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "ogpoe/runtime/application.hpp"
#include "ogpoe/runtime/config.hpp"
#include "ogpoe/runtime/rls_learner.hpp"

namespace ogpoe::runtime::test {

using TestLearner = RlsLearner<6, 3, 64>;
using TestSnapshot = TestLearner::Snapshot;

inline RuntimeConfig test_config() {
  RuntimeConfig c;
  c.period_us = 1000;
  c.realtime = RealtimeMode::BestEffort;
  c.n_init = 20;
  c.n_new = 5;
  c.joints = 6;
  for (int j = 0; j < 6; ++j) {
    c.home[j] = 0.0;
    c.min_position[j] = j < 3 ? -0.05 : -1.0;
    c.max_position[j] = j < 3 ? 0.05 : 1.0;
    c.max_rate[j] = j < 3 ? 0.05 : 1.0;
  }
  c.init_dwell_ms = 5;
  c.tracker_stale_ms = 50;
  c.joint_stale_ms = 20;
  c.stop_hold_cycles = 10;
  c.init_timeout_ms = 200;
  return c;
}

/// Follows q_j(t) = A_j sin(2 pi f t + phase_j) around zero, approached at 80 % of the rate limit,
/// predicting the tip at the commanded configuration. Can inject a NaN command at a given tick
/// and can finish after a number of learning ticks.
class FollowApp final : public Application<TestSnapshot> {
 public:
  void step(const StepInput<TestSnapshot>& in, StepOutput& out) noexcept override {
    const double t = static_cast<double>(learning_ticks_) * 1e-3;
    for (int j = 0; j < 6; ++j) {
      const double amp = j < 3 ? 2e-3 : 0.05;
      const double goal = center[j] + amp * std::sin(2.0 * 3.14159265358979 * 0.5 * t + 0.7 * j);
      const double max_step = 0.8 * (j < 3 ? 0.05 : 1.0) * 1e-3;
      const double d = goal - out.command.position[j];
      out.command.position[j] += d > max_step ? max_step : (d < -max_step ? -max_step : d);
    }
    if (in.model != nullptr && in.model->predict(out.command.position, out.mean, out.variance)) {
      out.has_prediction = true;
      ++predictions_;
    }
    if (nan_at_ != 0 && learning_ticks_ == nan_at_)
      out.command.position[2] = std::numeric_limits<double>::quiet_NaN();
    ++learning_ticks_;
    out.finished = finish_after_ != 0 && learning_ticks_ >= finish_after_;
  }
  bool make_init_sample(const JointState& j, const TrackerSample& t, int d, int r,
                        Sample& s) noexcept override {
    const bool ok = Application<TestSnapshot>::make_init_sample(j, t, d, r, s);
    if (poison_init_) s.y[0] = std::numeric_limits<double>::quiet_NaN();
    return ok;
  }
  double center[6] = {};  ///< trajectory centre (home)
  std::uint64_t learning_ticks_ = 0;
  std::uint64_t predictions_ = 0;
  std::uint64_t nan_at_ = 0;
  std::uint64_t finish_after_ = 0;
  bool poison_init_ = false;
};

}  // namespace ogpoe::runtime::test
