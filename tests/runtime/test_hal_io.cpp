// The runtime over the real HAL protocol stacks: the CiA 402 master driving six simulated drives
// on the in-process CAN network and the NDI tracker client reading the simulated Aurora-like
// tracker over a simulated serial line, in lock-step simulated time. The tracker measures the
// tip of the loopback plant's kinematics evaluated at the drives' actual positions.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/hal/ndi/tracker_client.hpp"
#include "ogpoe/hal/null.hpp"
#include "ogpoe/hal/sim_can.hpp"
#include "ogpoe/hal/sim_serial.hpp"
#include "ogpoe/runtime/hal_io.hpp"
#include "ogpoe/runtime/loopback_plant.hpp"
#include "ogpoe/runtime/operator_link.hpp"
#include "ogpoe/runtime/runtime.hpp"
#include "ogpoe/sim/cia402_drive.hpp"
#include "ogpoe/sim/ndi_tracker.hpp"
#include "runtime_fixture.hpp"

namespace ogpoe::runtime {
namespace {

using test::FollowApp;
using test::TestLearner;
using test::TestSnapshot;
namespace canopen = hal::canopen;

// Home: translations in the middle of each tube's stroke (from the HAL's CTR joint table),
// rotations at zero.
double home(std::size_t j) {
  const canopen::JointScale& s = canopen::kCtrJointTable[j];
  return j < 3 ? 0.5 * (s.min_unit + s.max_unit) : 0.0;
}

double joint_of(sim::SimDriveChain& drives, std::size_t j) {
  return canopen::kCtrJointTable[j].to_unit(drives.drive(j).position_counts());
}

struct DrivenTip final : sim::TipSource {
  explicit DrivenTip(sim::SimDriveChain& d) : drives(d) {}
  bool tip_position_m(std::uint64_t, double p[3]) noexcept override {
    double q[6];
    for (std::size_t j = 0; j < 6; ++j) q[j] = joint_of(drives, j);
    LoopbackPlant::forward(q, 6, p);
    return true;
  }
  sim::SimDriveChain& drives;
};

struct World {
  hal::ManualClock mc{1'000'000'000ULL};
  hal::SimCanNetwork net{mc};
  hal::SimCanPort* master_port = net.attach();
  hal::SimCanPort* drive_port = net.attach();
  sim::SimDriveChain drives;
  hal::SimSerialLink link{mc, 115200};
  DrivenTip tip{drives};
  sim::SimNdiTracker tracker;
  canopen::Cia402Master master;
  hal::ndi::NdiTrackerClient client;
  SimulatedClock clock{1'000'000'000LL};

  World() {
    std::int32_t initial[6];
    for (std::size_t j = 0; j < 6; ++j) initial[j] = canopen::kCtrJointTable[j].to_counts(home(j));
    drives.add_ctr_drives(initial);
    drives.poll(*drive_port, mc.now_ns());
    sim::TrackerParams tp;
    tracker.init(link.b(), tip, tp);
    client.init(link.a(), mc, hal::ndi::TrackerConfig{});
    canopen::MasterConfig mcfg;
    init_ok = master.init(*master_port, mc, mcfg);
    clock.set_advance_hook(&World::advance, this);
  }
  // The simulated world follows the loop's clock: devices run at the new time.
  static void advance(void* self, std::int64_t t_ns) noexcept {
    auto* w = static_cast<World*>(self);
    w->mc.set_ns(static_cast<std::uint64_t>(t_ns));
    w->drives.poll(*w->drive_port, w->mc.now_ns());
    w->tracker.poll(w->mc.now_ns());
  }
  static void step(void* self) {
    auto* w = static_cast<World*>(self);
    w->clock.sleep_until_ns(w->clock.now_ns() + 1'000'000);
  }
  bool init_ok = false;
};

RuntimeConfig hal_config() {
  RuntimeConfig c = test::test_config();
  for (std::size_t j = 0; j < 6; ++j) {
    c.home[j] = home(j);
    c.min_position[j] = canopen::kCtrJointTable[j].min_unit;
    c.max_position[j] = canopen::kCtrJointTable[j].max_unit;
  }
  c.tracker_stale_ms = 100;  // 40 Hz tracker: a frame every 25 ms
  c.init_dwell_ms = 30;      // the drives' 6 ms lag has settled
  return c;
}

TEST(HalRobotIo, LearnsTheTipThroughCanopenAndTheNdiProtocol) {
  World w;
  ASSERT_TRUE(w.init_ok);
  HalRobotIo io(w.master, w.client);
  ASSERT_TRUE(io.bring_up(w.mc, 1'000'000, 5'000'000'000ULL, &World::step, &w))
      << canopen::to_string(w.master.state()) << " (" << canopen::to_string(w.master.fault().cause)
      << ", joint " << w.master.fault().joint << ") / " << hal::ndi::to_string(w.client.state());
  TestLearner learner;
  FollowApp app;
  for (std::size_t j = 0; j < 6; ++j) app.center[j] = home(j);
  Runtime<TestLearner> rt(hal_config(), learner, io, app, [](const std::string&) {});
  std::string err;
  ASSERT_TRUE(rt.init(err)) << err;
  rt.run_lockstep(w.clock, 10000);
  const RuntimeStatus& st = rt.status();
  EXPECT_EQ(st.machine.stop_reason(), Reason::EndOfRun) << to_string(st.machine.stop_reason());
  EXPECT_EQ(st.init_samples.load(), 20u);
  EXPECT_GT(st.batches.load(), 10u);
  EXPECT_EQ(io.rejected_targets(), 0u);
  EXPECT_TRUE(w.master.running());
  // The model predicts the tracker-frame tip (base offset (0, 0, -0.3) m) within 2 mm: the
  // tracker noise is 0.48 mm RMS and the kinematics are nearly affine near home.
  const TestSnapshot* s = rt.snapshots().current();
  ASSERT_NE(s, nullptr);
  double q[6] = {home(0) + 1e-3, home(1) - 1e-3, home(2), 0.02, -0.03, 0.01};
  double p[3];
  LoopbackPlant::forward(q, 6, p);
  p[2] -= 0.3;
  double m[3];
  double v[3];
  ASSERT_TRUE(s->predict(q, m, v));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m[k], p[k], 2e-3) << k;
  // The drives really followed the commands.
  EXPECT_NEAR(joint_of(w.drives, 0), w.master.joint(0).actual_unit, 1e-3);
}

TEST(HalRobotIo, DriveFaultMidMotionIsAnIoFaultWithTheCauseInTheMaster) {
  World w;
  ASSERT_TRUE(w.init_ok);
  HalRobotIo io(w.master, w.client);
  ASSERT_TRUE(io.bring_up(w.mc, 1'000'000, 5'000'000'000ULL, &World::step, &w));
  TestLearner learner;
  FollowApp app;
  for (std::size_t j = 0; j < 6; ++j) app.center[j] = home(j);
  Runtime<TestLearner> rt(hal_config(), learner, io, app, [](const std::string&) {});
  std::string err;
  ASSERT_TRUE(rt.init(err));
  rt.run_lockstep(w.clock, 3000);  // mid-initialisation motions
  // Fresh runtime on the same (still running) robot, then a persistent overcurrent on joint 3.
  Runtime<TestLearner> rt2(hal_config(), learner, io, app, [](const std::string&) {});
  ASSERT_TRUE(rt2.init(err));
  struct Ctx {
    World* w;
    std::int64_t at;
  } ctx{&w, w.clock.now_ns() + 200'000'000};
  w.clock.set_advance_hook(
      [](void* c, std::int64_t t) noexcept {
        auto* x = static_cast<Ctx*>(c);
        World::advance(x->w, t);
        if (t == x->at) x->w->drives.drive(2).inject_fault(0x2310, true);
      },
      &ctx);
  rt2.run_lockstep(w.clock, 3000);
  EXPECT_EQ(rt2.status().machine.state(), RunState::Fault);
  EXPECT_EQ(rt2.status().machine.stop_reason(), Reason::IoError);
  EXPECT_EQ(w.master.fault().cause, canopen::FaultCause::DriveFault);
  EXPECT_EQ(w.master.fault().joint, 2u);
  EXPECT_GE(rt2.status().machine.recent(0).time_ns, ctx.at);
  // The cause reaches the operator's status text (ogpoe_opview status), not only the master.
  const std::string why = rt2.status().io_fault;
  EXPECT_NE(why.find("drives: drive fault, joint 2 (tube3_translation_m), EMCY 0x2310"),
            std::string::npos)
      << why;
  EXPECT_NE(format_status(rt2.status()).find("io_fault: drives: drive fault"), std::string::npos)
      << format_status(rt2.status());
}

// The tracker hand-off of tracker_loss = hold (ogpoe-robot's supervisor): another thread takes the
// client from the RT thread, re-initialises and restarts it, and gives it back, again and again,
// while the RT thread keeps cycling. The robot's I/O never fails for the tracker, the client
// tracks again after each hand-back, and ThreadSanitizer (tsan preset) sees no race.
TEST(HalRobotIo, TrackerHandOffToASupervisorThread) {
  World w;
  ASSERT_TRUE(w.init_ok);
  HalRobotIo io(w.master, w.client);
  io.set_tracker_recovery(true);
  ASSERT_TRUE(io.bring_up(w.mc, 1'000'000, 5'000'000'000ULL, &World::step, &w));
  JointCommand hold{};
  for (std::size_t j = 0; j < 6; ++j) hold.position[j] = w.master.joint(j).actual_unit;
  constexpr int kHandOffs = 5;
  // A re-opened device is a new line (a new pty or USB device): what the old session left in
  // flight stays on the old one.
  std::vector<std::unique_ptr<hal::SimSerialLink>> lines;
  for (int k = 0; k < kHandOffs; ++k)
    lines.push_back(std::make_unique<hal::SimSerialLink>(w.mc, 115200));
  std::atomic<int> handed_back{0};  // supervisor: hand-offs completed (client given back)
  std::atomic<int> recovered{0};    // RT side: hand-offs after which fresh frames arrived
  std::atomic<bool> stop{false};
  std::thread supervisor([&] {
    for (int k = 0; k < kHandOffs; ++k) {
      io.request_tracker_release();
      while (!io.tracker_released())
        if (stop.load()) return;
      // As after the tracker was restarted and its device re-opened.
      hal::SimSerialLink& line = *lines[static_cast<std::size_t>(k)];
      w.tracker.init(line.b(), w.tip, sim::TrackerParams{});
      w.client.init(line.a(), w.mc, hal::ndi::TrackerConfig{});
      w.client.start();
      io.reattach_tracker();
      handed_back.store(k + 1);
      while (recovered.load() < k + 1)  // the RT side confirms fresh frames
        if (stop.load()) return;
    }
  });
  int io_errors = 0, fresh = 0, seen_generation = 0;
  std::uint32_t last_frame = 0;
  // The RT side: cycle; the simulated world advances only while the RT thread owns the tracker
  // (the test's ManualClock is the one state the two threads would otherwise share).
  const auto t_end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (recovered.load() < kHandOffs && std::chrono::steady_clock::now() < t_end) {
    JointState j{};
    TrackerSample t{};
    if (io.read(j, t) == IoResult::Error) ++io_errors;
    if (io.write(hold) == IoResult::Error) ++io_errors;
    if (io.tracker_released()) continue;
    World::step(&w);
    const int gen = handed_back.load();
    if (gen != seen_generation) {  // a new hand-back: count its frames from now on
      seen_generation = gen;
      fresh = 0;
      last_frame = t.frame;
    }
    if (gen > recovered.load() && t.valid && t.frame != last_frame) {
      last_frame = t.frame;
      if (++fresh >= 3) recovered.store(gen);
    }
  }
  stop.store(true);
  supervisor.join();
  EXPECT_EQ(recovered.load(), kHandOffs);
  EXPECT_EQ(io_errors, 0);
  EXPECT_TRUE(w.master.running());
  EXPECT_TRUE(w.client.tracking());
}

}  // namespace
}  // namespace ogpoe::runtime
