// The RT loop end to end against the loopback plant: lock-step learning, determinism, zero heap
// allocations on the RT thread over 10^5 cycles, faults, stops, overruns, and a short wall-clock
// run through the real threads.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include <Eigen/Core>

#include "alloc_counter.hpp"
#include "ogpoe/runtime/loopback_plant.hpp"
#include "ogpoe/runtime/rt_loop.hpp"
#include "ogpoe/runtime/runtime.hpp"
#include "ogpoe/runtime/worker.hpp"
#include "runtime_fixture.hpp"

namespace ogpoe::runtime {
namespace {

using test::FollowApp;
using test::TestLearner;
using test::TestSnapshot;

const double kHome[8] = {};

struct LockstepRun {
  explicit LockstepRun(const RuntimeConfig& cfg)
      : clock(0),
        plant(clock, 6, kHome),
        runtime(cfg, learner, plant, app, [](const std::string&) {}) {
    std::string err;
    ok = runtime.init(err);
  }
  SimulatedClock clock;
  LoopbackPlant plant;
  TestLearner learner;
  FollowApp app;
  Runtime<TestLearner> runtime;
  bool ok = false;
};

TEST(RtLoopLockstep, InitialisesThenLearnsAndPredictsTheTip) {
  RuntimeConfig cfg = test::test_config();
  LockstepRun r(cfg);
  ASSERT_TRUE(r.ok);
  r.runtime.run_lockstep(r.clock, 8000);
  const RuntimeStatus& st = r.runtime.status();
  EXPECT_EQ(st.ticks.load(), 8000u);
  EXPECT_EQ(st.machine.state(), RunState::SafeStop);
  EXPECT_EQ(st.machine.stop_reason(), Reason::EndOfRun);
  EXPECT_EQ(st.init_samples.load(), 20u);
  EXPECT_GT(st.batches.load(), 10u);
  EXPECT_EQ(st.overruns.load(), 0u) << "simulated time never overruns";
  EXPECT_EQ(st.samples_dropped.load(), 0u);
  EXPECT_GT(r.app.predictions_, 1000u);
  // Transitions: boot -> initialisation -> learning -> safe stop.
  ASSERT_EQ(st.machine.transitions(), 3u);
  EXPECT_EQ(st.machine.recent(2).to, RunState::Initialisation);
  EXPECT_EQ(st.machine.recent(1).to, RunState::Learning);
  // The learned model predicts the plant's tip within 1 mm near home (the plant is nearly affine).
  const TestSnapshot* s = r.runtime.snapshots().current();
  ASSERT_NE(s, nullptr);
  double q[6] = {1e-3, -1e-3, 5e-4, 0.02, -0.03, 0.01};
  double p[3];
  LoopbackPlant::forward(q, 6, p);
  double m[3];
  double v[3];
  ASSERT_TRUE(s->predict(q, m, v));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m[k], p[k], 1e-3) << k;
  EXPECT_GT(r.plant.writes(), 7999u);
}

// Issue 15, item 3: until the first valid joint state no target goes out, and then the hold and
// the initial motion start where the robot is -- not at the invalid state's zeros. Before the
// fix the first commands were zeros and the plant ran towards them.
TEST(RtLoopLockstep, NoTargetBeforeTheFirstValidJointStateThenHoldWhereTheRobotIs) {
  const RuntimeConfig cfg = test::test_config();
  const double q0[8] = {0.01, -0.01, 0.02, 0.3, -0.2, 0.1};
  SimulatedClock clock(0);
  LoopbackPlant plant(clock, 6, q0);
  plant.set_invalid_reads(5);  // 5 ms: well inside joint_stale_ms
  TestLearner learner;
  FollowApp app;
  Runtime<TestLearner> runtime(cfg, learner, plant, app, [](const std::string&) {});
  std::string err;
  ASSERT_TRUE(runtime.init(err)) << err;
  const int ticks = 12;
  runtime.run_lockstep(clock, ticks);
  EXPECT_EQ(plant.no_target_writes(), 5u);
  EXPECT_FALSE(is_fault(runtime.status().machine.stop_reason()))
      << static_cast<int>(runtime.status().machine.stop_reason());
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(plant.joint(j), q0[j], ticks * cfg.max_rate[j] * 1e-3) << "joint " << j;
}

// Joints that never become valid: still no target, and the stale-joint fault after
// joint_stale_ms, exactly as a joint state that goes stale later.
TEST(RtLoopLockstep, JointStateThatNeverBecomesValidFaultsWithoutATarget) {
  const RuntimeConfig cfg = test::test_config();
  const double q0[8] = {0.01, -0.01, 0.02, 0.3, -0.2, 0.1};
  SimulatedClock clock(0);
  LoopbackPlant plant(clock, 6, q0);
  plant.set_invalid_reads(1000);
  TestLearner learner;
  FollowApp app;
  Runtime<TestLearner> runtime(cfg, learner, plant, app, [](const std::string&) {});
  std::string err;
  ASSERT_TRUE(runtime.init(err)) << err;
  runtime.run_lockstep(clock, 100);
  EXPECT_EQ(runtime.status().machine.stop_reason(), Reason::JointStateStale);
  EXPECT_EQ(plant.no_target_writes(), plant.writes()) << "not one target was sent";
  for (int j = 0; j < 6; ++j) EXPECT_EQ(plant.joint(j), q0[j]) << "joint " << j;
}

TEST(RtLoopLockstep, IsDeterministic) {
  RuntimeConfig cfg = test::test_config();
  LockstepRun a(cfg);
  LockstepRun b(cfg);
  a.runtime.run_lockstep(a.clock, 6000);
  b.runtime.run_lockstep(b.clock, 6000);
  const TestSnapshot* sa = a.runtime.snapshots().current();
  const TestSnapshot* sb = b.runtime.snapshots().current();
  ASSERT_NE(sa, nullptr);
  ASSERT_NE(sb, nullptr);
  EXPECT_EQ(sa->checksum, sb->checksum);
  EXPECT_EQ(sa->version, sb->version);
  EXPECT_EQ(a.plant.last_command().position[0], b.plant.last_command().position[0]);
}

TEST(RtLoopLockstep, TrackerDropoutFaultsAndHoldsPosition) {
  RuntimeConfig cfg = test::test_config();
  LockstepRun r(cfg);
  r.runtime.run_lockstep(r.clock, 4000);  // learning by now
  ASSERT_EQ(r.runtime.status().machine.state(), RunState::SafeStop);
  // Fresh runtime; drop the tracker in the middle of learning.
  LockstepRun f(cfg);
  struct Ctx {
    LoopbackPlant* plant;
    SimulatedClock* clock;
  } ctx{&f.plant, &f.clock};
  f.clock.set_advance_hook(
      [](void* c, std::int64_t t) noexcept {
        auto* x = static_cast<Ctx*>(c);
        if (t >= 3'000'000'000LL) x->plant->set_tracker_enabled(false);
      },
      &ctx);
  f.runtime.run_lockstep(f.clock, 6000);
  const RuntimeStatus& st = f.runtime.status();
  EXPECT_EQ(st.machine.state(), RunState::Fault);
  EXPECT_EQ(st.machine.stop_reason(), Reason::TrackerStale);
  const Transition& t = st.machine.recent(0);
  // The last frame came at most one tracker period (2.5 ms) before 3 s; stale after 50 ms.
  EXPECT_GE(t.time_ns, 3'047'000'000LL);
  EXPECT_LE(t.time_ns, 3'051'000'000LL) << "detected within one cycle of the stale limit";
  // Hold: the commands after the fault are all the same.
  const double held = f.plant.last_command().position[0];
  EXPECT_TRUE(std::isfinite(held));
  EXPECT_EQ(st.ticks.load(), t.tick + 1 + cfg.stop_hold_cycles) << "holds, then exits";
}

// tracker_loss = hold: a dropout while learning holds position (no samples, the application not
// stepped) and learning resumes with the first fresh frame; a hold longer than the timeout faults.
struct DropoutWindow {
  LoopbackPlant* plant;
  std::int64_t off_ns;
  std::int64_t on_ns;
  const RuntimeStatus* status = nullptr;
  // What the hold looked like 0.2 s and 0.4 s into the window.
  double command[2] = {};
  std::uint64_t pushed[2] = {};
  RunState state[2] = {};
  static void hook(void* c, std::int64_t t) noexcept {
    auto* x = static_cast<DropoutWindow*>(c);
    x->plant->set_tracker_enabled(t < x->off_ns || t >= x->on_ns);
    for (int k = 0; k < 2; ++k)
      if (x->status != nullptr && t == x->off_ns + 200'000'000LL * (k + 1)) {
        x->command[k] = x->plant->last_command().position[0];
        x->pushed[k] = x->status->samples_pushed.load();
        x->state[k] = x->status->machine.state();
      }
  }
};

TEST(RtLoopLockstep, TrackerLossHoldPolicyHoldsThenRecovers) {
  RuntimeConfig cfg = test::test_config();
  cfg.tracker_loss_hold = true;
  cfg.tracker_hold_timeout_ms = 2000;
  LockstepRun f(cfg);
  ASSERT_TRUE(f.ok);
  DropoutWindow w{&f.plant, 5'000'000'000LL, 6'000'000'000LL};  // 1 s without the tracker
  w.status = &f.runtime.status();
  f.clock.set_advance_hook(&DropoutWindow::hook, &w);
  f.runtime.run_lockstep(f.clock, 8000);
  const RuntimeStatus& st = f.runtime.status();
  EXPECT_EQ(st.machine.state(), RunState::SafeStop);
  EXPECT_EQ(st.machine.stop_reason(), Reason::EndOfRun);
  // ... -> Learning -> TrackerHold (lost) -> Learning (recovered) -> SafeStop (end of run)
  ASSERT_GE(st.machine.transitions(), 4u);
  const Transition& lost = st.machine.recent(2);
  const Transition& back = st.machine.recent(1);
  EXPECT_EQ(lost.to, RunState::TrackerHold);
  EXPECT_EQ(lost.reason, Reason::TrackerLost);
  EXPECT_GE(lost.time_ns, 5'047'000'000LL);
  EXPECT_LE(lost.time_ns, 5'051'000'000LL) << "detected within one cycle of the stale limit";
  EXPECT_EQ(back.from, RunState::TrackerHold);
  EXPECT_EQ(back.to, RunState::Learning);
  EXPECT_EQ(back.reason, Reason::TrackerRecovered);
  EXPECT_GE(back.time_ns, 6'000'000'000LL);
  EXPECT_LE(back.time_ns, 6'004'000'000LL) << "recovered with the first fresh frame";
  EXPECT_FALSE(is_fault(Reason::TrackerLost));
  EXPECT_FALSE(is_fault(Reason::TrackerRecovered));
  EXPECT_STREQ(to_string(RunState::TrackerHold), "tracker-hold");
  // Learning went on after the hold: more samples than at its end.
  EXPECT_GT(st.samples_pushed.load(), w.pushed[1]);
}

TEST(RtLoopLockstep, TrackerLossHoldPolicyHoldsStillAndFaultsAfterTheTimeout) {
  RuntimeConfig cfg = test::test_config();
  cfg.tracker_loss_hold = true;
  cfg.tracker_hold_timeout_ms = 500;
  LockstepRun f(cfg);
  ASSERT_TRUE(f.ok);
  DropoutWindow w{&f.plant, 5'000'000'000LL, 1LL << 62};  // never back
  w.status = &f.runtime.status();
  f.clock.set_advance_hook(&DropoutWindow::hook, &w);
  f.runtime.run_lockstep(f.clock, 8000);
  // In the hold (5.05 s ..): the same command, no sample pushed.
  EXPECT_EQ(w.state[0], RunState::TrackerHold) << "learning before the window, holding in it";
  EXPECT_EQ(w.state[1], RunState::TrackerHold);
  EXPECT_EQ(w.command[0], w.command[1]);
  EXPECT_EQ(w.pushed[0], w.pushed[1]);
  const RuntimeStatus& st = f.runtime.status();
  EXPECT_EQ(st.machine.state(), RunState::Fault);
  EXPECT_EQ(st.machine.stop_reason(), Reason::TrackerStale);
  EXPECT_GE(st.machine.recent(0).time_ns, 5'550'000'000LL);
  EXPECT_LE(st.machine.recent(0).time_ns, 5'552'000'000LL);
}

TEST(RtLoopLockstep, TrackerLossDuringInitialisationFaultsEvenWithTheHoldPolicy) {
  RuntimeConfig cfg = test::test_config();
  cfg.tracker_loss_hold = true;
  LockstepRun f(cfg);
  ASSERT_TRUE(f.ok);
  DropoutWindow w{&f.plant, 100'000'000LL, 1LL << 62};
  f.clock.set_advance_hook(&DropoutWindow::hook, &w);
  f.runtime.run_lockstep(f.clock, 1000);
  EXPECT_EQ(f.runtime.status().machine.state(), RunState::Fault);
  EXPECT_EQ(f.runtime.status().machine.stop_reason(), Reason::TrackerStale);
}

// A tracker that reports the pose of 30 ms ago: with tracker_latency_us unset the initialisation
// pairs frames measured while the robot was still moving with the settled joints; with it set,
// only frames measured after settling count, paired with the joints of their measurement time.
class InitRecorder final : public Application<TestSnapshot> {
 public:
  void step(const StepInput<TestSnapshot>&, StepOutput&) noexcept override {}
  bool make_init_sample(const JointState& joints, const TrackerSample& tracker, int d, int r,
                        Sample& out) noexcept override {
    double p[3];
    LoopbackPlant::forward(joints.position, 6, p);
    for (int k = 0; k < 3; ++k)
      worst_label_error = std::fmax(worst_label_error, std::fabs(p[k] - tracker.position_m[k]));
    ++samples;
    return Application<TestSnapshot>::make_init_sample(joints, tracker, d, r, out);
  }
  double worst_label_error = 0;  ///< |forward(x) - y| over the initialisation samples [m]
  int samples = 0;
};

double worst_init_label_error(bool aligned, int& samples) {
  RuntimeConfig cfg = test::test_config();
  cfg.init_dwell_ms = 5;  // shorter than the latency: frames right after settling are stale
  if (aligned) cfg.tracker_latency_us = 30000;
  SimulatedClock clock(0);
  LoopbackPlant plant(clock, 6, kHome);
  plant.set_tracker_latency_ns(30'000'000);
  TestLearner learner;
  InitRecorder app;
  Runtime<TestLearner> rt(cfg, learner, plant, app, [](const std::string&) {});
  std::string err;
  if (!rt.init(err)) return -1;
  rt.run_lockstep(clock, 8000);
  samples = app.samples;
  return app.worst_label_error;
}

TEST(RtLoopLockstep, TrackerLatencyIsCompensatedInTheInitialisationSamples) {
  int n_stale = 0, n_aligned = 0;
  const double stale = worst_init_label_error(false, n_stale);
  const double aligned = worst_init_label_error(true, n_aligned);
  std::printf("worst |forward(x) - y| of the init samples: %.3g m unaligned, %.3g m aligned\n",
              stale, aligned);
  EXPECT_EQ(n_stale, 20);
  EXPECT_EQ(n_aligned, 20);
  EXPECT_GT(stale, 1e-4) << "frames measured while moving, paired with the settled joints";
  EXPECT_LT(aligned, 1e-12) << "each frame paired with the joints of its measurement time";
}

// Model-lag supervision (max_model_lag_ms): a learner whose updates keep failing leaves the
// model behind the samples; the loop measures the lag and faults when it exceeds the limit.
class FailingAfter {
 public:
  static constexpr int kInputDim = TestLearner::kInputDim;
  static constexpr int kOutputDim = TestLearner::kOutputDim;
  using Snapshot = TestLearner::Snapshot;
  explicit FailingAfter(int ok_batches) : ok_(ok_batches) {}
  Status add_batch(const double* x, const double* y, int n) noexcept {
    if (ok_-- > 0) return inner_.add_batch(x, y, n);
    return Status::CholeskyFailed;  // nothing changed
  }
  void export_snapshot(Snapshot& s) const noexcept { inner_.export_snapshot(s); }
  std::size_t serialized_size() const noexcept { return inner_.serialized_size(); }
  std::size_t serialize(std::uint8_t* b, std::size_t c) const noexcept {
    return inner_.serialize(b, c);
  }
  Status deserialize(const std::uint8_t* b, std::size_t n) noexcept {
    return inner_.deserialize(b, n);
  }
  int experts() const noexcept { return inner_.experts(); }

 private:
  TestLearner inner_;
  int ok_;
};

struct LagRun {
  LagRun(const RuntimeConfig& cfg, int ok_batches)
      : clock(0),
        plant(clock, 6, kHome),
        learner(ok_batches),
        runtime(cfg, learner, plant, app, [](const std::string&) {}) {
    std::string err;
    ok = runtime.init(err);
  }
  SimulatedClock clock;
  LoopbackPlant plant;
  FailingAfter learner;
  FollowApp app;
  Runtime<FailingAfter> runtime;
  bool ok = false;
};

TEST(RtLoopLockstep, ModelLagStaysWithinABatchWhenTheTrainerKeepsUp) {
  RuntimeConfig cfg = test::test_config();
  cfg.max_model_lag_ms = 100;
  LagRun r(cfg, 1 << 30);
  ASSERT_TRUE(r.ok);
  r.runtime.run_lockstep(r.clock, 8000);
  const RuntimeStatus& st = r.runtime.status();
  EXPECT_EQ(st.machine.stop_reason(), Reason::EndOfRun);
  // Lock-step trains before every tick: a complete batch never waits a whole cycle.
  EXPECT_LT(st.max_model_lag_ns.load(), 1'000'000);
  EXPECT_GT(st.samples_in_model.load(), 100u);
  EXPECT_LE(st.samples_pushed.load() - st.samples_in_model.load(),
            static_cast<std::uint64_t>(cfg.n_new));
}

TEST(RtLoopLockstep, UpdatesThatKeepFailingAreTheModelStaleFault) {
  RuntimeConfig cfg = test::test_config();
  cfg.max_model_lag_ms = 300;
  LagRun r(cfg, 3);  // the first model and two updates, then every update fails
  ASSERT_TRUE(r.ok);
  r.runtime.run_lockstep(r.clock, 20000);
  const RuntimeStatus& st = r.runtime.status();
  EXPECT_EQ(st.machine.state(), RunState::Fault);
  EXPECT_EQ(st.machine.stop_reason(), Reason::ModelStale);
  EXPECT_TRUE(is_fault(Reason::ModelStale));
  EXPECT_GT(st.max_model_lag_ns.load(), 300'000'000);
  // Detected within a cycle of the limit; the lag grows on through the stop_hold_cycles of hold.
  EXPECT_LT(st.max_model_lag_ns.load(), 302'000'000 + 1'000'000LL * cfg.stop_hold_cycles);
  EXPECT_EQ(st.samples_in_model.load(), static_cast<std::uint64_t>(cfg.n_init + 2 * cfg.n_new));
  EXPECT_GT(st.train_failures.load(), 0u);
  // Off (0): measured, never a fault.
  cfg.max_model_lag_ms = 0;
  LagRun off(cfg, 3);
  off.runtime.run_lockstep(off.clock, 8000);
  EXPECT_EQ(off.runtime.status().machine.stop_reason(), Reason::EndOfRun);
  EXPECT_GT(off.runtime.status().max_model_lag_ns.load(), 1'000'000'000);
}

TEST(RtLoopLockstep, NonFiniteApplicationCommandFaults) {
  RuntimeConfig cfg = test::test_config();
  LockstepRun r(cfg);
  r.app.nan_at_ = 100;
  r.runtime.run_lockstep(r.clock, 10000);
  EXPECT_EQ(r.runtime.status().machine.state(), RunState::Fault);
  EXPECT_EQ(r.runtime.status().machine.stop_reason(), Reason::NonFiniteCommand);
  EXPECT_TRUE(std::isfinite(r.plant.last_command().position[2])) << "NaN never reaches the plant";
}

TEST(RtLoopLockstep, ReadErrorFaultsWithIoError) {
  RuntimeConfig cfg = test::test_config();
  LockstepRun r(cfg);
  struct Ctx {
    LoopbackPlant* plant;
  } ctx{&r.plant};
  r.clock.set_advance_hook(
      [](void* c, std::int64_t t) noexcept {
        if (t >= 500'000'000LL) static_cast<Ctx*>(c)->plant->set_fail_reads(true);
      },
      &ctx);
  r.runtime.run_lockstep(r.clock, 10000);
  EXPECT_EQ(r.runtime.status().machine.stop_reason(), Reason::IoError);
  EXPECT_GT(r.runtime.status().io_errors.load(), 0u);
}

TEST(RtLoopLockstep, NoModelAfterInitialisationFaults) {
  RuntimeConfig cfg = test::test_config();
  LockstepRun r(cfg);
  r.app.poison_init_ = true;  // NaN targets: the learner refuses the batch
  r.runtime.run_lockstep(r.clock, 20000);
  EXPECT_EQ(r.runtime.status().machine.stop_reason(), Reason::NoModelAfterInit);
  EXPECT_EQ(r.runtime.status().train_failures.load(), 1u);
  EXPECT_EQ(r.runtime.status().batches.load(), 0u);
}

TEST(RtLoopLockstep, ApplicationFinishEndsTheRunInSafeStop) {
  RuntimeConfig cfg = test::test_config();
  LockstepRun r(cfg);
  r.app.finish_after_ = 500;
  r.runtime.run_lockstep(r.clock, 0);
  EXPECT_EQ(r.runtime.status().machine.state(), RunState::SafeStop);
  EXPECT_EQ(r.runtime.status().machine.stop_reason(), Reason::EndOfRun);
  EXPECT_EQ(r.app.learning_ticks_, 500u);
}

TEST(RtLoopLockstep, OperatorStopRequest) {
  RuntimeConfig cfg = test::test_config();
  LockstepRun r(cfg);
  struct Ctx {
    Runtime<TestLearner>* rt;
  } ctx{&r.runtime};
  r.clock.set_advance_hook(
      [](void* c, std::int64_t t) noexcept {
        if (t >= 1'000'000'000LL) static_cast<Ctx*>(c)->rt->request_stop();
      },
      &ctx);
  r.runtime.run_lockstep(r.clock, 0);
  EXPECT_EQ(r.runtime.status().machine.stop_reason(), Reason::OperatorStop);
  EXPECT_EQ(r.runtime.status().machine.recent(0).time_ns / 1000000, 1000);
}

TEST(RtLoopLockstep, OverrunsAreCountedAndSkippedNeverQueued) {
  RuntimeConfig cfg = test::test_config();
  LockstepRun r(cfg);
  // Every 100th cycle "takes" 3.5 periods: 3 deadlines are missed and skipped each time.
  struct Ctx {
    SimulatedClock* clock;
    int n = 0;
  } ctx{&r.clock};
  r.clock.set_advance_hook(
      [](void* c, std::int64_t) noexcept {
        auto* x = static_cast<Ctx*>(c);
        if (++x->n % 100 == 50) x->clock->advance_ns(3'500'000);
      },
      &ctx);
  r.runtime.run_lockstep(r.clock, 1000);
  const RuntimeStatus& st = r.runtime.status();
  EXPECT_EQ(st.overruns.load(), 30u);
  EXPECT_EQ(st.ticks.load(), 1000u);
  EXPECT_GE(st.timing[Stage::WakeLatency].max_ns(), 3'500'000);
  // The deadlines stay on the period grid: skipped, not shifted. The last (undelayed) wake-up is
  // exactly (ticks - 1 + skipped) periods after the first deadline.
  const std::int64_t start = st.loop_start_ns.load();
  EXPECT_EQ(st.last_wake_ns.load() - start, (999 + 30) * 1'000'000LL);
}

TEST(RtLoopLockstep, ConsecutiveOverrunLimitFaults) {
  RuntimeConfig cfg = test::test_config();
  cfg.max_consecutive_overruns = 3;
  LockstepRun r(cfg);
  struct Ctx {
    SimulatedClock* clock;
    int n = 0;
  } ctx{&r.clock};
  r.clock.set_advance_hook(
      [](void* c, std::int64_t) noexcept {
        auto* x = static_cast<Ctx*>(c);
        if (++x->n > 200) x->clock->advance_ns(1'500'000);
      },
      &ctx);
  r.runtime.run_lockstep(r.clock, 1000);
  EXPECT_EQ(r.runtime.status().machine.stop_reason(), Reason::TooManyOverruns);
}

// Zero heap allocations on the RT thread across 10^5 cycles, with the worker training
// concurrently on its own thread (its allocations are its own and not counted).
TEST(RtLoopAllocation, ZeroAllocationsOverOneHundredThousandCycles) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  RuntimeConfig cfg = test::test_config();
  cfg.init_timeout_ms = 100000;
  SimulatedClock clock(0);
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  RuntimeStatus status;
  SampleRing samples;
  SnapshotBuffer<TestSnapshot> snapshots;
  TelemetryRing telemetry;
  MonotonicClock worker_clock;
  WorkerConfig wc;
  wc.n_init = cfg.n_init;
  wc.n_new = cfg.n_new;
  TrainingWorker<TestLearner> worker(learner, samples, snapshots, status, worker_clock, wc);
  std::atomic<bool> stop{false};
  std::thread trainer([&] { worker.run(stop); });
  std::thread logger([&] {
    TelemetryRecord rec;
    while (!stop.load()) {
      while (telemetry.pop(rec)) {
      }
      std::this_thread::yield();
    }
  });
  std::atomic<bool> no_signal{false};
  RtLoop<TestLearner>::Parts parts{clock,     plant,  app,        samples,
                                   snapshots, status, &telemetry, &no_signal};
  RtLoop<TestLearner> loop(parts, cfg);
  std::uint64_t allocations = 0;
  {
    ogpoe::test::AllocationScope scope;
    Eigen::internal::set_is_malloc_allowed(false);
    loop.run(100000);
    Eigen::internal::set_is_malloc_allowed(true);
    allocations = scope.count();
  }
  stop.store(true);
  trainer.join();
  logger.join();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(loop.ticks(), 100000u);
  EXPECT_EQ(status.machine.stop_reason(), Reason::EndOfRun);
  EXPECT_GT(status.batches.load(), 10u) << "the worker trained while the loop ran";
  EXPECT_GT(app.predictions_, 0u);
}

// The same with the real monotonic clock and real sleeps (10^4 cycles at 100 us).
TEST(RtLoopAllocation, ZeroAllocationsWithTheMonotonicClock) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  RuntimeConfig cfg = test::test_config();
  cfg.period_us = 100;
  cfg.tracker_stale_ms = 10000;
  cfg.joint_stale_ms = 10000;
  cfg.init_timeout_ms = 100000;
  // Allocation is under test here, not timing: under qemu or on a loaded machine 100 us periods
  // overrun in runs, and the default limit (50 in a row) would fault the loop before 10^4 cycles.
  cfg.max_consecutive_overruns = 0;
  MonotonicClock clock;
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  RuntimeStatus status;
  SampleRing samples;
  SnapshotBuffer<TestSnapshot> snapshots;
  RtLoop<TestLearner>::Parts parts{clock, plant, app, samples, snapshots, status, nullptr, nullptr};
  RtLoop<TestLearner> loop(parts, cfg);
  ogpoe::test::AllocationScope scope;
  loop.run(10000);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(loop.ticks(), 10000u);
}

// Wall-clock run through the real threads (best-effort realtime), with telemetry.
TEST(RuntimeRealtime, ShortRunThroughTheThreadTable) {
  RuntimeConfig cfg = test::test_config();
  cfg.tracker_stale_ms = 1000;  // a shared CI machine can stall the loop for a few ms
  cfg.joint_stale_ms = 1000;
  cfg.init_timeout_ms = 5000;
  const std::string tlm = ::testing::TempDir() + "ogpoe_rt_short.tlm";
  cfg.telemetry_path = tlm;
  MonotonicClock clock;
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  std::vector<std::string> logs;
  Runtime<TestLearner> rt(cfg, learner, plant, app,
                          [&logs](const std::string& m) { logs.push_back(m); });
  std::string err;
  ASSERT_TRUE(rt.init(err)) << err;
  ASSERT_EQ(rt.run_realtime(1500, false), 0);
  const RuntimeStatus& st = rt.status();
  EXPECT_EQ(st.ticks.load(), 1500u);
  EXPECT_EQ(st.machine.stop_reason(), Reason::EndOfRun);
  EXPECT_EQ(st.timing[Stage::WakeLatency].count(), 1500u);
  EXPECT_GT(st.init_samples.load(), 0u);
  EXPECT_EQ(rt.telemetry().written(), 1500u - st.telemetry_dropped.load());
  EXPECT_EQ(st.telemetry_dropped.load(), 0u);
  // Where the process may use SCHED_FIFO (root / CAP_SYS_NICE), the RT thread really got it.
  if (have_rt_privileges()) {
    EXPECT_TRUE(rt.rt_report().fifo) << rt.rt_report().text;
  }
  for (const std::string& m : logs) std::printf("runtime: %s\n", m.c_str());
}

}  // namespace
}  // namespace ogpoe::runtime
