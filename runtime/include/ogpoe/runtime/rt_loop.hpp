// The periodic real-time loop (after ros2_control_node + sleeping_policies and libfranka's
// ControlLoop): sleep to an absolute deadline, read, predict + application step, safety, write,
// telemetry; next += period; missed periods are counted and skipped, never queued.
//
// The loop reaches time only through LoopClock, hardware only through RobotIo, and the model only
// through the snapshot triple buffer, so the same code runs in wall-clock real time and in
// lock-step simulated time. It never allocates, never locks, never prints; its only blocking call
// is the clock's sleep.
#pragma once

#include <atomic>
#include <cstdint>

#include "ogpoe/runtime/application.hpp"
#include "ogpoe/runtime/clock.hpp"
#include "ogpoe/runtime/config.hpp"
#include "ogpoe/runtime/init_motion.hpp"
#include "ogpoe/runtime/io.hpp"
#include "ogpoe/runtime/learner.hpp"
#include "ogpoe/runtime/runtime_status.hpp"
#include "ogpoe/runtime/safety.hpp"
#include "ogpoe/runtime/snapshot_buffer.hpp"
#include "ogpoe/runtime/telemetry.hpp"

namespace ogpoe::runtime {

template <typename L>
class RtLoop {
 public:
  static_assert(check_learner<L>());
  using Snapshot = typename L::Snapshot;
  static constexpr int kD = L::kInputDim;
  static constexpr int kR = L::kOutputDim;
  static_assert(kD <= kMaxJoints && kR <= kMaxOutputs, "dimensions exceed the I/O structs");

  struct Parts {
    LoopClock& clock;
    RobotIo& io;
    Application<Snapshot>& app;
    SampleRing& samples;
    SnapshotBuffer<Snapshot>& snapshots;
    RuntimeStatus& status;
    TelemetryRing* telemetry;              ///< nullptr = no telemetry
    const std::atomic<bool>* signal_stop;  ///< set by SIGINT/SIGTERM; nullptr = none
  };
  /// Called at the start of every cycle, before the cycle's work (lock-step: the worker trains
  /// on every completed batch here, so each tick sees the model of all earlier batches).
  using Hook = void (*)(void* context) noexcept;

  RtLoop(const Parts& parts, const RuntimeConfig& cfg) noexcept
      : p_(parts),
        period_ns_(static_cast<std::int64_t>(cfg.period_us) * 1000),
        n_init_(cfg.n_init),
        init_timeout_ns_(cfg.init_timeout_ms * 1000000),
        max_consecutive_overruns_(cfg.max_consecutive_overruns),
        stop_hold_cycles_(cfg.stop_hold_cycles),
        safety_(cfg.safety_limits()),
        init_(cfg.init_motion()),
        tracker_latency_ns_(cfg.tracker_latency_us * 1000),
        tracker_loss_hold_(cfg.tracker_loss_hold),
        tracker_stale_ns_(cfg.tracker_stale_ms * 1000000),
        tracker_hold_timeout_ns_(cfg.tracker_hold_timeout_ms * 1000000),
        n_new_(cfg.n_new),
        max_model_lag_ns_(cfg.max_model_lag_ms * 1000000) {}

  void set_before_tick(Hook hook, void* context) noexcept {
    hook_ = hook;
    hook_context_ = context;
  }

  /// Runs cycles on the calling thread until the state is SafeStop/Fault and stop_hold_cycles
  /// hold cycles were sent, or until max_ticks cycles (0 = no limit; then EndOfRun safe stop).
  void run(std::uint64_t max_ticks) noexcept {
    std::int64_t next = p_.clock.now_ns() + period_ns_;
    p_.status.loop_start_ns.store(next, std::memory_order_relaxed);
    std::uint64_t held = 0;
    std::uint32_t consecutive_overruns = 0;
    for (;;) {
      p_.clock.sleep_until_ns(next);
      if (hook_ != nullptr) hook_(hook_context_);
      cycle(next);
      if (p_.status.machine.terminal() && ++held > stop_hold_cycles_) break;
      if (max_ticks != 0 && tick_ >= max_ticks) {
        p_.status.machine.safe_stop(Reason::EndOfRun, tick_, p_.clock.now_ns());
        break;
      }
      next += period_ns_;
      const std::int64_t now = p_.clock.now_ns();
      if (now > next) {  // overrun: skip every deadline already missed
        const std::int64_t missed = (now - next) / period_ns_ + 1;
        next += missed * period_ns_;
        add(p_.status.overruns, static_cast<std::uint64_t>(missed));
        if (max_consecutive_overruns_ != 0 && ++consecutive_overruns >= max_consecutive_overruns_) {
          safety_.latch(Reason::TooManyOverruns);
          p_.status.machine.fault(Reason::TooManyOverruns, tick_, now);
        }
      } else {
        consecutive_overruns = 0;
      }
    }
  }

  /// One cycle whose deadline was `planned_ns` (public for tests).
  void cycle(std::int64_t planned_ns) noexcept {
    RuntimeStatus& st = p_.status;
    StateMachine& sm = st.machine;
    const std::int64_t t_wake = p_.clock.now_ns();
    st.last_wake_ns.store(t_wake, std::memory_order_relaxed);
    const std::int64_t latency = t_wake - planned_ns;
    st.timing[Stage::WakeLatency].record(latency);

    // ---- read ----
    const IoResult rr = p_.io.read(joints_, tracker_);
    const std::int64_t t_read = p_.clock.now_ns();
    if (rr == IoResult::Error) io_fault(t_read);
    joint_history_.push(joints_);  // valid, newer states only
    const bool new_frame = tracker_.valid && (!have_frame_ || tracker_.frame != last_frame_);
    if (tracker_.valid) {
      have_frame_ = true;
      last_frame_ = tracker_.frame;
    }
    const Snapshot* model = p_.snapshots.acquire();

    // ---- state machine, step ----
    if (sm.state() == RunState::Boot) sm.start(st.resumed.load(), tick_, t_read);
    if (st.stop_requested.load(std::memory_order_relaxed))
      sm.safe_stop(Reason::OperatorStop, tick_, t_read);
    if (p_.signal_stop != nullptr && p_.signal_stop->load(std::memory_order_relaxed))
      sm.safe_stop(Reason::Signal, tick_, t_read);

    StepOutput out;
    out.command = safety_.hold_command();
    out.has_prediction = false;
    out.finished = false;
    if (!safety_.armed()) {  // until the first valid joint state: propose where the robot is
      for (int j = 0; j < kD; ++j) out.command.position[j] = joints_.position[j];
    }
    if (tracker_loss_hold_) tracker_supervision(new_frame, t_read);
    const std::int64_t model_lag = model_lag_ns(t_read);
    const RunState state = sm.state();
    if (state == RunState::Initialisation) {
      initialisation_step(model, t_read, out);
    } else if (state == RunState::Learning) {
      const StepInput<Snapshot> in{tick_,     t_read, joints_,         tracker_,
                                   new_frame, model,  &joint_history_, tracker_latency_ns_,
                                   model_lag};
      p_.app.step(in, out);
      if (out.finished) sm.safe_stop(Reason::EndOfRun, tick_, t_read);
      Sample s;
      if (p_.app.make_sample(in, kD, kR, s)) {
        p_.samples.push(s);
        note_push(t_read);
        add(st.samples_pushed, 1);
      }
    }
    const std::int64_t t_step = p_.clock.now_ns();

    // ---- safety (always) ----
    JointCommand command;
    if (sm.terminal()) {
      command = safety_.armed() ? safety_.hold_command() : out.command;
      if (!safety_.armed())
        safety_.apply(out.command, joints_, tracker_, t_step, period_ns_, command);
    } else {
      const Reason r = safety_.apply(out.command, joints_, tracker_, t_step, period_ns_, command);
      if (r != Reason::None) sm.fault(r, tick_, t_step);
    }
    st.saturated.store(safety_.saturated(), std::memory_order_relaxed);
    st.rate_limited.store(safety_.rate_limited(), std::memory_order_relaxed);
    const std::int64_t t_safety = p_.clock.now_ns();

    // ---- write ----
    if (p_.io.write(command) == IoResult::Error) io_fault(t_safety);
    const std::int64_t t_write = p_.clock.now_ns();

    st.timing[Stage::Read].record(t_read - t_wake);
    st.timing[Stage::Step].record(t_step - t_read);
    st.timing[Stage::Safety].record(t_safety - t_step);
    st.timing[Stage::Write].record(t_write - t_safety);
    st.timing[Stage::Cycle].record(t_write - t_wake);
    st.snapshots_acquired.store(p_.snapshots.acquired(), std::memory_order_relaxed);

    if (p_.telemetry != nullptr) {
      TelemetryRecord rec{};
      rec.tick = tick_;
      rec.planned_ns = planned_ns;
      rec.wake_ns = t_wake;
      rec.state = static_cast<std::uint8_t>(sm.state());
      rec.reason = static_cast<std::uint8_t>(sm.stop_reason());
      rec.joints = static_cast<std::uint8_t>(kD);
      rec.outputs = static_cast<std::uint8_t>(kR);
      rec.tracker_valid = tracker_.valid ? 1 : 0;
      rec.has_prediction = out.has_prediction ? 1 : 0;
      rec.tracker_frame = tracker_.frame;
      rec.experts = static_cast<std::uint32_t>(st.experts.load(std::memory_order_relaxed));
      rec.overruns = st.overruns.load(std::memory_order_relaxed);
      rec.snapshot_count = p_.snapshots.acquired();
      for (int j = 0; j < kD; ++j) {
        rec.joint_position[j] = joints_.position[j];
        rec.command[j] = command.position[j];
      }
      for (int k = 0; k < 3; ++k) rec.tracker_m[k] = tracker_.position_m[k];
      if (out.has_prediction)
        for (int r = 0; r < kR; ++r) {
          rec.mean[r] = out.mean[r];
          rec.variance[r] = out.variance[r];
        }
      const std::int64_t d[kStageCount] = {latency,           t_read - t_wake,    t_step - t_read,
                                           t_safety - t_step, t_write - t_safety, t_write - t_wake};
      for (std::size_t k = 0; k < kStageCount; ++k) rec.stage_ns[k] = clamp32(d[k]);
      p_.telemetry->push(rec);
    }
    ++tick_;
    st.ticks.store(tick_, std::memory_order_relaxed);
  }

  std::uint64_t ticks() const noexcept { return tick_; }
  const SafetyFilter& safety() const noexcept { return safety_; }
  const JointState& last_joints() const noexcept { return joints_; }
  const TrackerSample& last_tracker() const noexcept { return tracker_; }

 private:
  static void add(std::atomic<std::uint64_t>& c, std::uint64_t n) noexcept {
    c.store(c.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }
  static std::int32_t clamp32(std::int64_t v) noexcept {
    if (v > 2147483647LL) return 2147483647;
    if (v < -2147483647LL) return -2147483647;
    return static_cast<std::int32_t>(v);
  }
  /// A failed read or write: counted, hold from now on, latched I/O fault.
  void io_fault(std::int64_t t_ns) noexcept {
    add(p_.status.io_errors, 1);
    if (!io_fault_described_) {  // once: readers may be reading it after the first fault
      p_.io.describe_fault(p_.status.io_fault, sizeof(p_.status.io_fault));
      io_fault_described_ = true;
    }
    safety_.latch(Reason::IoError);
    p_.status.machine.fault(Reason::IoError, tick_, t_ns);
  }

  void note_push(std::int64_t t_ns) noexcept { push_ns_[pushed_++ % kPushTimes] = t_ns; }

  /// The model's lag behind the samples: how long the oldest complete batch (n_init first, then
  /// n_new; dropped samples count as handled) has waited for a published model that contains it.
  /// Exceeding max_model_lag_ms while learning is the ModelStale fault.
  std::int64_t model_lag_ns(std::int64_t now) noexcept {
    RuntimeStatus& st = p_.status;
    const std::uint64_t handled = st.samples_in_model.load(std::memory_order_acquire) +
                                  st.samples_dropped.load(std::memory_order_relaxed);
    const bool first = handled == 0 && !st.resumed.load(std::memory_order_relaxed);
    const std::uint64_t batch = static_cast<std::uint64_t>(first ? n_init_ : n_new_);
    std::int64_t lag = 0;
    if (pushed_ >= handled + batch) {
      // The sample that completed the oldest waiting batch (or the oldest push still known).
      std::uint64_t k = handled + batch - 1;
      if (pushed_ - k > kPushTimes) k = pushed_ - kPushTimes;
      lag = now - push_ns_[k % kPushTimes];
    }
    st.model_lag_ns.store(lag, std::memory_order_relaxed);
    if (lag > st.max_model_lag_ns.load(std::memory_order_relaxed))
      st.max_model_lag_ns.store(lag, std::memory_order_relaxed);
    if (max_model_lag_ns_ > 0 && lag > max_model_lag_ns_ &&
        st.machine.state() == RunState::Learning) {
      safety_.latch(Reason::ModelStale);
      st.machine.fault(Reason::ModelStale, tick_, now);
    }
    return lag;
  }

  /// tracker_loss = hold (the safety filter does not check the tracker then): a stale tracker
  /// while learning holds position (TrackerHold: the application is not stepped, nothing is
  /// trained) until a fresh frame arrives; while initialising, or held longer than the hold
  /// timeout, it is the TrackerStale fault as without the policy.
  void tracker_supervision(bool new_frame, std::int64_t now) noexcept {
    if (!safety_.armed()) return;  // the filter's joint-state checks come first
    StateMachine& sm = p_.status.machine;
    const std::int64_t t_ref = tracker_.valid ? tracker_.timestamp_ns : safety_.armed_ns();
    const bool stale = now - t_ref > tracker_stale_ns_;
    const RunState s = sm.state();
    if (s == RunState::Learning && stale) {
      sm.tracker_hold(tick_, now);
      hold_since_ns_ = now;
    } else if (s == RunState::Initialisation && stale) {
      safety_.latch(Reason::TrackerStale);
      sm.fault(Reason::TrackerStale, tick_, now);
    } else if (s == RunState::TrackerHold && !stale && new_frame) {
      sm.tracker_recovered(tick_, now);
    } else if (s == RunState::TrackerHold && tracker_hold_timeout_ns_ > 0 &&
               now - hold_since_ns_ > tracker_hold_timeout_ns_) {
      safety_.latch(Reason::TrackerStale);
      sm.fault(Reason::TrackerStale, tick_, now);
    }
  }

  void initialisation_step(const Snapshot* model, std::int64_t now, StepOutput& out) noexcept {
    RuntimeStatus& st = p_.status;
    if (!init_started_) {
      // The initial motion starts where the robot is: wait (no target) for a valid joint state.
      if (!joints_.valid) return;
      init_.begin(joints_.position);
      init_started_ = true;
    }
    out.command = init_.step(period_ns_);
    if (collected_ < n_init_) {
      const bool new_frame = tracker_.valid && tracker_.frame != init_frame_;
      // With a known tracker latency the frame must have been measured after the robot settled
      // there, and pairs with the joints of its measurement time.
      if (init_.settled() && init_settled_ns_ == 0) init_settled_ns_ = now;
      JointState measured = joints_;
      const std::int64_t measured_ns = tracker_.timestamp_ns - tracker_latency_ns_;
      const bool aligned =
          tracker_latency_ns_ == 0 || (measured_ns >= init_settled_ns_ &&
                                       joint_history_.at(measured_ns, kD, measured.position));
      if (init_.settled() && new_frame && joints_.valid && aligned) {
        Sample s;
        if (p_.app.make_init_sample(measured, tracker_, kD, kR, s)) {
          p_.samples.push(s);
          note_push(now);
          ++collected_;
          add(st.init_samples, 1);
          add(st.samples_pushed, 1);
          init_frame_ = tracker_.frame;
          init_.next_target();
          init_settled_ns_ = 0;
          if (collected_ == n_init_) init_done_ns_ = now;
        }
      } else if (!init_.settled()) {
        init_frame_ = tracker_.frame;  // only frames measured after settling count
        init_settled_ns_ = 0;
      }
      return;
    }
    // All N_init samples handed over: wait (holding the last target) for the first model.
    if (model != nullptr && model->predict(joints_.position, out.mean, out.variance)) {
      out.has_prediction = true;
      st.machine.init_complete(tick_, now);
    } else if (now - init_done_ns_ > init_timeout_ns_) {
      safety_.latch(Reason::NoModelAfterInit);
      st.machine.fault(Reason::NoModelAfterInit, tick_, now);
    }
  }

  Parts p_;
  std::int64_t period_ns_;
  int n_init_;
  std::int64_t init_timeout_ns_;
  std::uint32_t max_consecutive_overruns_;
  std::uint64_t stop_hold_cycles_;
  SafetyFilter safety_;
  InitMotion init_;
  std::int64_t tracker_latency_ns_;
  bool tracker_loss_hold_;
  std::int64_t tracker_stale_ns_;
  std::int64_t tracker_hold_timeout_ns_;
  std::int64_t hold_since_ns_ = 0;
  int n_new_;
  std::int64_t max_model_lag_ns_;
  /// When each recent sample was pushed (by sample number, modulo): the model-lag clock.
  static constexpr std::size_t kPushTimes = 1024;
  std::int64_t push_ns_[kPushTimes] = {};
  std::uint64_t pushed_ = 0;
  Hook hook_ = nullptr;
  void* hook_context_ = nullptr;
  std::uint64_t tick_ = 0;
  JointState joints_{};
  LoopJointHistory joint_history_;
  TrackerSample tracker_{};
  bool have_frame_ = false;
  std::uint32_t last_frame_ = 0;
  std::uint32_t init_frame_ = 0xFFFFFFFFU;
  int collected_ = 0;
  bool init_started_ = false;
  bool io_fault_described_ = false;
  std::int64_t init_settled_ns_ = 0;  ///< when the init motion settled at its target
  std::int64_t init_done_ns_ = 0;
};

}  // namespace ogpoe::runtime
