// The CTR experiment's application on the RT thread (the paper's predict / move / measure /
// update cycle over a list of joint-space points), shared by the in-process runtime driver
// (ctr_runtime.cpp) and the robot executable (runtime/robot, ogpoe-robot): for each point it
// predicts the tip with the analytical, learned and hybrid models, ramps the command there at
// the configured speeds, holds until the drives have settled, takes the next tracker frame as
// the measurement (the sample the worker trains on) and waits for a snapshot that contains it
// before predicting the next point. Every cycle it can also predict the tip at the measured
// joints with both GP models (the 1 kHz prediction rate).
//
// Bounded work per cycle, no allocation after construction (records are preallocated), no locks.
#pragma once

#include <time.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "ctr_learner.hpp"
#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/runtime/application.hpp"
#include "ogpoe/runtime/timing.hpp"

namespace ogpoe::ctr::experiments {

inline std::int64_t mono_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// Histogram (RT-safe, 1 us bins below 1 ms) plus exact max and sum.
struct Durations {
  ogpoe::runtime::DurationHistogram hist;
  std::int64_t max_ns = 0;
  double sum_ns = 0;
  void record(std::int64_t ns) noexcept {
    hist.record(ns);
    if (ns > max_ns) max_ns = ns;
    sum_ns += static_cast<double>(ns);
  }
  Quantiles quantiles_us() const noexcept {
    Quantiles q;
    q.count = static_cast<long>(hist.total());
    if (q.count == 0) return q;
    q.mean = 1e-3 * sum_ns / static_cast<double>(q.count);
    q.median = static_cast<double>(hist.quantile_us(0.5));
    q.p99 = static_cast<double>(hist.quantile_us(0.99));
    q.max = 1e-3 * static_cast<double>(max_ns);
    return q;
  }
};

/// Switches the simulated obstacle (the dynamic-load experiment); absent on a real rig.
class ObstacleSwitch {
 public:
  virtual ~ObstacleSwitch() = default;
  virtual void request_obstacle(bool on) noexcept = 0;
};

struct AppConfig {
  const std::vector<JointVector>* points = nullptr;
  int passes = 2;
  bool obstacle_first_pass = false;
  long init_samples = kInitialSamples;
  double speed[6] = {};              ///< ramp speed per joint [m/s, rad/s]
  std::int64_t period_ns = 1000000;  ///< the RT loop period (one ramp step per cycle)
  std::int64_t settle_ns = 20000000;
  std::int64_t model_timeout_ns = 2000000000;
  bool predict_every_tick = true;
  double base_in_tracker_m[3] = {};
};

// The experiment on the RT thread: bounded work per cycle, no allocation (all records are
// preallocated), no locks.
class TrajectoryApp final : public ogpoe::runtime::Application<CtrLearner::Snapshot> {
 public:
  /// `rt_mean` is the hybrid snapshot's mean function context (the RT side's): the app points it
  /// at one of its two solvers before each prediction. Init-only: primes both solvers (a cold
  /// Cosserat solve far from its warm start path-follows for milliseconds; in the loop every
  /// solve then starts next to its previous one).
  TrajectoryApp(const AppConfig& c, ObstacleSwitch* obstacle, const RobotDesign& design,
                CosseratMean& rt_mean, const JointVector& start)
      : cfg_(c),
        obstacle_(obstacle),
        analytical_(design),
        tick_solver_(design),
        rt_mean_(rt_mean),
        total_(static_cast<int>(c.points->size()) * c.passes),
        records_(static_cast<std::size_t>(total_)),
        frames_(static_cast<std::size_t>(total_), 0),
        frame_ns_(static_cast<std::size_t>(total_), 0) {
    model_wait_ms_.reserve(static_cast<std::size_t>(total_));
    TipState t;
    analytical_.solve(c.points->front(), t);
    tick_solver_.solve(start, t);
    rt_mean_.model = &tick_solver_;  // also for the runtime's own predict (end of initialisation)
  }

  void step(const ogpoe::runtime::StepInput<CtrLearner::Snapshot>& in,
            ogpoe::runtime::StepOutput& out) noexcept override {
    const CtrLearner::Snapshot* m = in.model;
    ++learning_ticks;
    if (!started_) {
      for (int j = 0; j < 6; ++j) cmd_[j] = out.command.position[j];
      started_ = true;
      // The samples already in the model (the initial batch; after a resumed checkpoint, all
      // it had learned): each measured point waits for the snapshot with one more.
      base_samples_ = m != nullptr ? m->samples : cfg_.init_samples;
      begin_point(m);
    }
    if (cfg_.predict_every_tick && m != nullptr && in.joints.valid) {
      double mean[3], var[3];
      std::int64_t t0 = mono_ns();
      const bool ok = m->learned.predict(in.joints.position, mean, var);
      std::int64_t t1 = mono_ns();
      predict_learned.record(t1 - t0);
      t0 = t1;
      rt_mean_.model = &tick_solver_;  // follows the measured joints
      const bool okh = m->hybrid.predict(in.joints.position, out.mean, out.variance);
      t1 = mono_ns();
      predict_hybrid.record(t1 - t0);
      out.has_prediction = okh;
      if (ok && okh) ++predictions;
    }
    switch (phase_) {
      case Phase::Move:
        if (ramp()) {
          phase_ = Phase::Settle;
          t_phase_ = in.now_ns;
        }
        break;
      case Phase::Settle:
        if (in.now_ns - t_phase_ >= cfg_.settle_ns) {
          frame0_ = in.tracker.frame;
          settled_ns_ = in.now_ns;
          phase_ = Phase::Measure;
        }
        break;
      case Phase::Measure:
        // The first tracker frame measured after the drives settled is this point's measurement
        // (measured = its timestamp minus the tracker's latency, when the runtime knows it).
        if (in.new_tracker_frame && in.tracker.valid && in.tracker.frame != frame0_ &&
            in.joints.valid && in.tracker.timestamp_ns - in.tracker_latency_ns >= settled_ns_) {
          StepRecord& r = records_[static_cast<std::size_t>(point_)];
          for (int k = 0; k < 3; ++k) r.measured_mm[k] = to_robot_mm(in.tracker, k);
          frames_[static_cast<std::size_t>(point_)] = in.tracker.frame;
          frame_ns_[static_cast<std::size_t>(point_)] = in.tracker.timestamp_ns;
          sample_now_ = true;
          ++pushed_;
          t_phase_ = in.now_ns;
          phase_ = Phase::WaitModel;
        }
        break;
      case Phase::WaitModel:
        // The paper's cycle: the next prediction uses the model updated with this measurement.
        if (m != nullptr && m->samples >= base_samples_ + pushed_) {
          if (model_wait_ms_.size() < model_wait_ms_.capacity())
            model_wait_ms_.push_back(1e-6 * static_cast<double>(in.now_ns - t_phase_));
          next_point(m);
        } else if (in.now_ns - t_phase_ > cfg_.model_timeout_ns) {
          ++stale_points;
          next_point(m);
        }
        break;
      case Phase::Done:
        out.finished = true;
        break;
    }
    for (int j = 0; j < 6; ++j) out.command.position[j] = cmd_[j];
  }

  bool make_sample(const ogpoe::runtime::StepInput<CtrLearner::Snapshot>& in, int, int,
                   ogpoe::runtime::Sample& s) noexcept override {
    if (!sample_now_) return false;
    sample_now_ = false;
    if (!fill_sample(in.joints, in.tracker, s)) return false;
    // The joints at the frame's measurement time (runtime.md, time alignment).
    const std::int64_t measured_ns = in.tracker.timestamp_ns - in.tracker_latency_ns;
    if (in.tracker_latency_ns > 0 && in.joint_history != nullptr &&
        !in.joint_history->at(measured_ns, 6, s.x))
      return false;
    s.t_ns = measured_ns;
    return true;
  }
  bool make_init_sample(const ogpoe::runtime::JointState& joints,
                        const ogpoe::runtime::TrackerSample& tracker, int, int,
                        ogpoe::runtime::Sample& s) noexcept override {
    return fill_sample(joints, tracker, s);
  }

  /// After the run (the RT thread has ended): the record of every point begun, and the tracker
  /// frame each measured point was measured in (0: not measured).
  const std::vector<StepRecord>& records() const noexcept { return records_; }
  const std::vector<std::uint32_t>& frames() const noexcept { return frames_; }
  /// The measured frames' timestamps (the tracker client's edge time, CLOCK_MONOTONIC).
  const std::vector<std::int64_t>& frame_timestamps() const noexcept { return frame_ns_; }
  int points_total() const noexcept { return total_; }

  Durations predict_learned, predict_hybrid, predict_analytical;
  std::uint64_t predictions = 0, stale_points = 0, learning_ticks = 0;
  long analytical_failures = 0;
  const std::vector<double>& model_wait_ms() const noexcept { return model_wait_ms_; }

 private:
  enum class Phase { Move, Settle, Measure, WaitModel, Done };

  double to_robot_mm(const ogpoe::runtime::TrackerSample& t, int k) const noexcept {
    // Tracker frame -> robot frame: the field generator's nominal placement (the registration
    // a real set-up measures once); the remaining registration error is the TrueRobot's.
    return 1e3 * (t.position_m[k] - cfg_.base_in_tracker_m[k]);
  }
  bool fill_sample(const ogpoe::runtime::JointState& joints,
                   const ogpoe::runtime::TrackerSample& tracker,
                   ogpoe::runtime::Sample& s) const noexcept {
    if (!joints.valid || !tracker.valid) return false;
    for (int j = 0; j < 6; ++j) s.x[j] = joints.position[j];
    for (int k = 0; k < 3; ++k) s.y[k] = to_robot_mm(tracker, k);
    s.t_ns = tracker.timestamp_ns;
    return true;
  }

  // Predictions of the three models for the commanded configuration of the current point.
  void begin_point(const CtrLearner::Snapshot* m) noexcept {
    if (point_ >= total_) {
      phase_ = Phase::Done;
      return;
    }
    const int n = static_cast<int>(cfg_.points->size());
    const int pass = point_ / n;
    const int index = point_ % n;
    if (index == 0 && cfg_.obstacle_first_pass && obstacle_ != nullptr)
      obstacle_->request_obstacle(pass == 0);
    const JointVector& q = (*cfg_.points)[static_cast<std::size_t>(index)];
    StepRecord& r = records_[static_cast<std::size_t>(point_)];
    r.pass = pass;
    r.index = index;
    TipState tip;
    std::int64_t t0 = mono_ns();
    if (analytical_.solve(q, tip) != Status::Ok) ++analytical_failures;
    predict_analytical.record(mono_ns() - t0);
    for (int k = 0; k < 3; ++k) r.predicted_mm[0][k] = 1e3 * tip.position_m(k);
    if (m != nullptr) {
      double var[3];
      m->learned.predict(q.data(), r.predicted_mm[1], var);
      // The hybrid mean at q is the analytical model at q: its solver has just converged there.
      rt_mean_.model = &analytical_;
      m->hybrid.predict(q.data(), r.predicted_mm[2], var);
      r.experts_learned = m->learned.count;
      r.experts_hybrid = m->hybrid.count;
    }
    for (int j = 0; j < 6; ++j) target_[j] = q(j);
    phase_ = Phase::Move;
  }
  void next_point(const CtrLearner::Snapshot* m) noexcept {
    ++point_;
    begin_point(m);
  }
  // Moves the command towards the target at the ramp speeds; true once there.
  bool ramp() noexcept {
    bool arrived = true;
    for (int j = 0; j < 6; ++j) {
      const double d = target_[j] - cmd_[j];
      const double max_step = cfg_.speed[j] * 1e-9 * static_cast<double>(cfg_.period_ns);
      if (std::fabs(d) > max_step) {
        cmd_[j] += d > 0 ? max_step : -max_step;
        arrived = false;
      } else {
        cmd_[j] = target_[j];
      }
    }
    return arrived;
  }

  AppConfig cfg_;
  ObstacleSwitch* obstacle_;
  CosseratModel analytical_;   ///< RT thread: follows the points (also the hybrid mean there)
  CosseratModel tick_solver_;  ///< RT thread: follows the measured joints (hybrid mean per tick)
  CosseratMean& rt_mean_;
  int total_;
  std::vector<StepRecord> records_;
  std::vector<std::uint32_t> frames_;
  std::vector<std::int64_t> frame_ns_;
  std::vector<double> model_wait_ms_;
  Phase phase_ = Phase::Move;
  bool started_ = false;
  bool sample_now_ = false;
  int point_ = 0;
  long pushed_ = 0;
  long base_samples_ = 0;
  std::int64_t t_phase_ = 0;
  std::int64_t settled_ns_ = 0;
  std::uint32_t frame0_ = 0;
  double cmd_[6] = {};
  double target_[6] = {};
};

}  // namespace ogpoe::ctr::experiments
