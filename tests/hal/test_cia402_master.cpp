// The CiA 402 master against six simulated drives over the in-process CAN bus.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "cia402_fixture.hpp"

namespace co = ogpoe::hal::canopen;
using ogpoe::test::Cia402Rig;

TEST(Cia402Master, RejectsBadConfig) {
  Cia402Rig rig;
  co::JointScale dup[2] = {co::kCtrJointTable[0], co::kCtrJointTable[0]};
  rig.config.joints = dup;
  rig.config.joint_count = 2;
  EXPECT_FALSE(rig.init());
  rig.config.joints = co::kCtrJointTable;
  rig.config.joint_count = 0;
  EXPECT_FALSE(rig.init());
  rig.config.joint_count = co::Cia402Master::kMaxJoints + 1;
  EXPECT_FALSE(rig.init());
  co::JointScale zero = co::kCtrJointTable[0];
  zero.counts_per_unit = 0.0;
  rig.config.joints = &zero;
  rig.config.joint_count = 1;
  EXPECT_FALSE(rig.init());
}

TEST(Cia402Master, ScalingTableRoundTrips) {
  for (const co::JointScale& s : co::kCtrJointTable) {
    const double mid = 0.5 * (s.min_unit + s.max_unit);
    EXPECT_NEAR(s.to_unit(s.to_counts(mid)), mid, 1.0 / s.counts_per_unit);
  }
  // 2 mm lead screw with 8192 counts/rev: 1 mm = 4096 counts.
  EXPECT_EQ(co::kCtrJointTable[0].to_counts(0.001), 4096);
  EXPECT_EQ(co::kCtrJointTable[0].unit, co::JointUnit::Metres);
  EXPECT_EQ(co::kCtrJointTable[3].unit, co::JointUnit::Radians);
  EXPECT_EQ(co::kCtrJointTable[3].to_counts(2.0 * M_PI), 81920);
  EXPECT_EQ(co::kCtrJointTable[0].to_counts(1e300), INT32_MAX);
  EXPECT_EQ(co::kCtrJointTable[0].to_counts(std::nan("")), INT32_MIN);
}

TEST(Cia402Master, BringsSixDrivesToOperationEnabledInCsp) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::None);
  for (std::size_t i = 0; i < 6; ++i) {
    ogpoe::sim::SimCia402Drive& d = rig.drives.drive(i);
    EXPECT_EQ(d.state(), co::Cia402State::OperationEnabled) << i;
    EXPECT_EQ(d.nmt(), co::NmtState::Operational) << i;
    EXPECT_EQ(d.mode(), co::kModeCyclicSyncPosition) << i;
    EXPECT_EQ(rig.master.joint(i).state, co::Cia402State::OperationEnabled);
    EXPECT_TRUE(rig.master.joint(i).configured);
    EXPECT_EQ(d.sdo_writes(), 16u) << "every configuration write reached drive " << i;
  }
  EXPECT_EQ(rig.master.counters().sdo_transfers, 6u * 17u);
  EXPECT_EQ(rig.master.counters().invalid_frames, 0u);
}

TEST(Cia402Master, FollowsCyclicTargetsWithFirstOrderLag) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  // A 1 Hz sine on every joint: 10 mm on translations (around 50 mm), 0.5 rad on rotations.
  double max_err[6] = {};
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    for (std::size_t j = 0; j < 6; ++j) {
      const double amp = j < 3 ? 0.010 : 0.5;
      const double base = j < 3 ? -0.050 : 0.0;
      const double ramp = std::fmin(1.0, t / 0.5);  // start from rest
      ASSERT_TRUE(rig.master.set_target(j, base * ramp + ramp * amp * std::sin(2 * M_PI * t)));
    }
    rig.step();
    ASSERT_TRUE(rig.master.running()) << co::to_string(rig.master.fault().cause);
    if (k > 1000) {
      for (std::size_t j = 0; j < 6; ++j) {
        const co::JointScale& s = rig.master.scale(j);
        const double target = s.to_unit(rig.master.joint(j).target_counts);
        max_err[j] = std::fmax(max_err[j], std::fabs(rig.master.joint(j).actual_unit - target));
      }
    }
  }
  // Lag 6 ms + 2 cycles of transport: |error| <= v_max * 8 ms.
  for (std::size_t j = 0; j < 6; ++j) {
    const double v_max = (j < 3 ? 0.010 : 0.5) * 2 * M_PI;
    EXPECT_LT(max_err[j], v_max * 0.008) << j;
    EXPECT_GT(max_err[j], 0.0) << "a lag must be visible on joint " << j;
  }
  EXPECT_NEAR(rig.master.joint(0).actual_unit, -0.050, 0.0101);
}

TEST(Cia402Master, ClampsTargetsToTheTable) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  EXPECT_FALSE(rig.master.set_target(0, -0.5));  // beyond the 431 mm of tube 1
  EXPECT_TRUE(rig.master.joint(0).target_clamped);
  EXPECT_EQ(rig.master.joint(0).target_counts, rig.master.scale(0).to_counts(-0.431));
  EXPECT_FALSE(rig.master.set_target(2, 0.01));  // beta_i <= 0
  EXPECT_TRUE(rig.master.set_target(2, -0.1));
  EXPECT_FALSE(rig.master.set_target(0, std::nan("")));
  EXPECT_FALSE(rig.master.set_target(17, 0.0));
}

TEST(Cia402Master, CycleDoesNotAllocate) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  ogpoe::test::AllocationScope scope;
  for (int k = 0; k < 100; ++k) {
    rig.master.set_target(0, -0.001 * k * 1e-2);
    rig.master.cycle();
    rig.drives.poll(*rig.drive_port, rig.clock.now_ns());
    rig.clock.advance_ns(1000000);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(rig.master.running());
}

TEST(Cia402Master, OrderlyStopDisablesDrives) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  rig.master.stop();
  rig.drives.poll(*rig.drive_port, rig.clock.now_ns());
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(rig.drives.drive(i).nmt(), co::NmtState::Stopped);
    EXPECT_NE(rig.drives.drive(i).state(), co::Cia402State::OperationEnabled);
  }
  EXPECT_EQ(rig.master.state(), co::MasterState::Stopped);
}
