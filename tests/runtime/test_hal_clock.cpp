// The RT loop on the HAL's clocks through HalLoopClock: hal::ManualClock in lock-step (the same
// result as the runtime's SimulatedClock) and hal::LinuxClock in wall-clock time.
#include <gtest/gtest.h>

#include "ogpoe/hal/linux_clock.hpp"
#include "ogpoe/hal/null.hpp"
#include "ogpoe/runtime/hal_clock.hpp"
#include "ogpoe/runtime/loopback_plant.hpp"
#include "ogpoe/runtime/rt_loop.hpp"
#include "ogpoe/runtime/worker.hpp"
#include "runtime_fixture.hpp"

namespace ogpoe::runtime {
namespace {

using test::FollowApp;
using test::TestLearner;
using test::TestSnapshot;

const double kHome[8] = {};

struct Rig {
  explicit Rig(LoopClock& c) : clock(c), plant(c, 6, kHome) {}
  LoopClock& clock;
  LoopbackPlant plant;
  TestLearner learner;
  FollowApp app;
  RuntimeStatus status;
  SampleRing samples;
  SnapshotBuffer<TestSnapshot> snapshots;
};

std::uint64_t run_lockstep(LoopClock& clock, std::uint64_t ticks, Rig& rig) {
  MonotonicClock wall;
  WorkerConfig wc;
  wc.n_init = 20;
  wc.n_new = 5;
  TrainingWorker<TestLearner> worker(rig.learner, rig.samples, rig.snapshots, rig.status, wall, wc);
  RtLoop<TestLearner>::Parts parts{clock,         rig.plant,  rig.app, rig.samples,
                                   rig.snapshots, rig.status, nullptr, nullptr};
  RtLoop<TestLearner> loop(parts, test::test_config());
  loop.set_before_tick(
      [](void* w) noexcept { static_cast<TrainingWorker<TestLearner>*>(w)->step(); }, &worker);
  loop.run(ticks);
  const TestSnapshot* s = rig.snapshots.current();
  return s == nullptr ? 0 : s->checksum;
}

TEST(HalLoopClock, ManualClockLockstepMatchesTheSimulatedClock) {
  hal::ManualClock manual(0);
  HalLoopClock hal_clock(manual);
  Rig a(hal_clock);
  const std::uint64_t with_hal = run_lockstep(hal_clock, 6000, a);
  SimulatedClock sim(0);
  Rig b(sim);
  const std::uint64_t with_sim = run_lockstep(sim, 6000, b);
  EXPECT_NE(with_hal, 0u) << "a model was learned";
  EXPECT_EQ(with_hal, with_sim);
  EXPECT_EQ(manual.now_ns(), 6000ULL * 1'000'000ULL);
  EXPECT_EQ(a.status.overruns.load(), 0u);
  EXPECT_EQ(hal_clock.sleep_errors(), 0u);
}

TEST(HalLoopClock, LinuxClockRunsInWallClockTime) {
  hal::LinuxClock linux_clock;
  HalLoopClock clock(linux_clock);
  RuntimeConfig cfg = test::test_config();
  cfg.tracker_stale_ms = 1000;
  cfg.joint_stale_ms = 1000;
  Rig rig(clock);
  RtLoop<TestLearner>::Parts parts{clock,         rig.plant,  rig.app, rig.samples,
                                   rig.snapshots, rig.status, nullptr, nullptr};
  RtLoop<TestLearner> loop(parts, cfg);
  const std::int64_t t0 = clock.now_ns();
  loop.run(200);
  const std::int64_t elapsed = clock.now_ns() - t0;
  EXPECT_EQ(loop.ticks(), 200u);
  EXPECT_GE(elapsed, 200'000'000) << "200 periods of 1 ms cannot take less than 200 ms";
  EXPECT_GE(rig.status.timing[Stage::WakeLatency].min_ns(), 0) << "never wakes before its deadline";
}

}  // namespace
}  // namespace ogpoe::runtime
