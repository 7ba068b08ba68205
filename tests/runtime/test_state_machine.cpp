// State machine transitions and the safety post-processing, in isolation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ogpoe/runtime/safety.hpp"
#include "ogpoe/runtime/state_machine.hpp"

namespace ogpoe::runtime {
namespace {

TEST(StateMachine, NormalLifecycleIsRecorded) {
  StateMachine sm;
  EXPECT_EQ(sm.state(), RunState::Boot);
  EXPECT_FALSE(sm.init_complete(0, 0)) << "cannot skip initialisation from boot";
  ASSERT_TRUE(sm.start(false, 1, 10));
  EXPECT_EQ(sm.state(), RunState::Initialisation);
  EXPECT_FALSE(sm.start(false, 2, 20)) << "start only from boot";
  ASSERT_TRUE(sm.init_complete(5, 50));
  EXPECT_EQ(sm.state(), RunState::Learning);
  ASSERT_TRUE(sm.safe_stop(Reason::OperatorStop, 9, 90));
  EXPECT_EQ(sm.state(), RunState::SafeStop);
  EXPECT_EQ(sm.stop_reason(), Reason::OperatorStop);
  EXPECT_FALSE(sm.safe_stop(Reason::Signal, 10, 100)) << "safe stop is terminal";
  ASSERT_EQ(sm.transitions(), 3u);
  EXPECT_EQ(sm.recent(0).from, RunState::Learning);
  EXPECT_EQ(sm.recent(0).to, RunState::SafeStop);
  EXPECT_EQ(sm.recent(0).tick, 9u);
  EXPECT_EQ(sm.recent(2).reason, Reason::Started);
}

TEST(StateMachine, ResumeGoesStraightToLearning) {
  StateMachine sm;
  ASSERT_TRUE(sm.start(true, 0, 0));
  EXPECT_EQ(sm.state(), RunState::Learning);
  EXPECT_EQ(sm.recent(0).reason, Reason::ResumedFromCheckpoint);
}

TEST(StateMachine, FaultIsLatchedFromAnyStateAndKeepsTheFirstReason) {
  for (int from = 0; from < 4; ++from) {
    StateMachine sm;
    if (from >= 1) sm.start(false, 0, 0);
    if (from >= 2) sm.init_complete(1, 1);
    if (from == 3) sm.safe_stop(Reason::EndOfRun, 2, 2);
    ASSERT_TRUE(sm.fault(Reason::TrackerStale, 3, 3)) << "from state " << from;
    EXPECT_EQ(sm.state(), RunState::Fault);
    EXPECT_FALSE(sm.fault(Reason::IoError, 4, 4));
    EXPECT_FALSE(sm.safe_stop(Reason::OperatorStop, 4, 4));
    EXPECT_FALSE(sm.init_complete(4, 4));
    EXPECT_EQ(sm.stop_reason(), Reason::TrackerStale);
  }
}

TEST(StateMachine, ReasonsAreClassified) {
  StateMachine sm;
  EXPECT_FALSE(sm.fault(Reason::OperatorStop, 0, 0)) << "not a fault reason";
  EXPECT_FALSE(sm.safe_stop(Reason::IoError, 0, 0)) << "a fault reason is not a safe stop";
  EXPECT_EQ(sm.state(), RunState::Boot);
  EXPECT_STREQ(to_string(Reason::TrackerStale), "tracker sample stale");
}

TEST(StateMachine, HistoryWrapsAround) {
  StateMachine sm;
  sm.start(false, 0, 0);
  sm.init_complete(1, 1);
  sm.fault(Reason::IoError, 2, 2);
  EXPECT_EQ(sm.transitions(), 3u);
  EXPECT_EQ(sm.recent(0).reason, Reason::IoError);
}

class SafetyTest : public ::testing::Test {
 protected:
  SafetyTest() {
    lim.joints = 2;
    lim.min_position[0] = -1;
    lim.max_position[0] = 1;
    lim.min_position[1] = -2;
    lim.max_position[1] = 2;
    lim.max_rate_per_s[0] = 1.0;  // 1 mm per 1 ms cycle
    lim.max_rate_per_s[1] = 1.0;
    lim.tracker_stale_ns = 10'000'000;
    lim.joint_stale_ns = 5'000'000;
    js.valid = true;
    js.timestamp_ns = 0;
    tr.valid = true;
    tr.timestamp_ns = 0;
  }
  JointCommand cmd(double a, double b) {
    JointCommand c{};
    c.position[0] = a;
    c.position[1] = b;
    return c;
  }
  SafetyLimits lim;
  JointState js{};
  TrackerSample tr{};
  static constexpr std::int64_t kDt = 1'000'000;
};

TEST_F(SafetyTest, PassesValidCommandsAndHoldsTheLastOne) {
  SafetyFilter f(lim);
  JointCommand out;
  EXPECT_EQ(f.apply(cmd(0.0005, 0), js, tr, 0, kDt, out), Reason::None);
  EXPECT_DOUBLE_EQ(out.position[0], 0.0005);
  EXPECT_EQ(f.apply(cmd(0.001, 0.0009), js, tr, 1000000, kDt, out), Reason::None);
  EXPECT_DOUBLE_EQ(f.hold_command().position[1], 0.0009);
}

TEST_F(SafetyTest, NonFiniteFaultsAndHolds) {
  SafetyFilter f(lim);
  JointCommand out;
  ASSERT_EQ(f.apply(cmd(0.0005, 0), js, tr, 0, kDt, out), Reason::None);
  EXPECT_EQ(f.apply(cmd(std::numeric_limits<double>::quiet_NaN(), 0), js, tr, 1, kDt, out),
            Reason::NonFiniteCommand);
  EXPECT_DOUBLE_EQ(out.position[0], 0.0005) << "hold the last accepted command";
  // Latched: a valid command afterwards is still replaced by hold.
  EXPECT_EQ(f.apply(cmd(0.0006, 0), js, tr, 2, kDt, out), Reason::NonFiniteCommand);
  EXPECT_DOUBLE_EQ(out.position[0], 0.0005);
  EXPECT_EQ(f.latched(), Reason::NonFiniteCommand);
}

TEST_F(SafetyTest, InfinityIsNonFinite) {
  SafetyFilter f(lim);
  JointCommand out;
  EXPECT_EQ(f.apply(cmd(0, std::numeric_limits<double>::infinity()), js, tr, 0, kDt, out),
            Reason::NonFiniteCommand);
  EXPECT_DOUBLE_EQ(out.position[1], 0.0) << "hold = measured position before any command";
}

TEST_F(SafetyTest, SaturationFaultsOrClamps) {
  js.position[0] = 0.9995;
  SafetyFilter f(lim);
  JointCommand out;
  EXPECT_EQ(f.apply(cmd(1.0005, 0), js, tr, 0, kDt, out), Reason::CommandOutOfLimits);
  EXPECT_DOUBLE_EQ(out.position[0], 0.9995);
  lim.saturation = LimitAction::Clamp;
  SafetyFilter c(lim);
  EXPECT_EQ(c.apply(cmd(1.0005, 0), js, tr, 0, kDt, out), Reason::None);
  EXPECT_DOUBLE_EQ(out.position[0], 1.0);
  EXPECT_EQ(c.saturated(), 1u);
}

TEST_F(SafetyTest, RateLimitFaultsOrClamps) {
  SafetyFilter f(lim);
  JointCommand out;
  EXPECT_EQ(f.apply(cmd(0.002, 0), js, tr, 0, kDt, out), Reason::RateLimitExceeded);
  EXPECT_DOUBLE_EQ(out.position[0], 0.0);
  lim.rate = LimitAction::Clamp;
  SafetyFilter c(lim);
  EXPECT_EQ(c.apply(cmd(0.002, -0.5), js, tr, 0, kDt, out), Reason::None);
  EXPECT_NEAR(out.position[0], 0.001, 1e-12);
  EXPECT_NEAR(out.position[1], -0.001, 1e-12);
  EXPECT_EQ(c.rate_limited(), 2u);
}

TEST_F(SafetyTest, StaleTrackerFaults) {
  SafetyFilter f(lim);
  JointCommand out;
  js.timestamp_ns = 10'500'000;
  EXPECT_EQ(f.apply(cmd(0, 0), js, tr, 10'000'000, kDt, out), Reason::None);
  EXPECT_EQ(f.apply(cmd(0, 0), js, tr, 10'000'001, kDt, out), Reason::TrackerStale);
}

TEST_F(SafetyTest, NoTrackerSampleAtAllFaultsAfterTheStaleTime) {
  tr.valid = false;
  SafetyFilter f(lim);
  JointCommand out;
  js.timestamp_ns = 100'000'000;
  EXPECT_EQ(f.apply(cmd(0, 0), js, tr, 100'000'000, kDt, out), Reason::None);
  EXPECT_EQ(f.apply(cmd(0, 0), js, tr, 105'000'000, kDt, out), Reason::None);
  EXPECT_EQ(f.apply(cmd(0, 0), js, tr, 110'000'001, kDt, out), Reason::TrackerStale);
}

TEST_F(SafetyTest, StaleJointStateFaults) {
  SafetyFilter f(lim);
  JointCommand out;
  tr.timestamp_ns = 6'000'000;
  EXPECT_EQ(f.apply(cmd(0, 0), js, tr, 6'000'000, kDt, out), Reason::JointStateStale);
}

}  // namespace
}  // namespace ogpoe::runtime
