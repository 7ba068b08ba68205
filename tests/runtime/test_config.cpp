// The configuration format: defaults, every key type, and errors that name the line.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ogpoe/runtime/config.hpp"

namespace ogpoe::runtime {
namespace {

std::string parse_error(const std::string& text) {
  RuntimeConfig c;
  ConfigError e;
  if (parse_config(text, c, e)) return "";
  return e.message;
}

TEST(Config, ParsesEveryKindOfValue) {
  const std::string text = R"(# a full configuration
period_us = 500
realtime = enforce   # trailing comment
rt_priority = 90
rt_cpu = -1
cpu_dma_latency_us = -1
joints = 3
joint_kinds = translation, rotation, rotation
home = 0.01, 0.1, -0.1
min_position = -0.02, -3.1, -3.1
max_position = 0.03, 3.1, 3.1
max_rate = 0.01, 0.5, 0.5
saturation = clamp
rate_limit = fault
n_init = 50
n_new = 10
init_translation_amplitude_mm = 2.5
init_rotation_amplitude_deg = 5
checkpoint_dir = /tmp/ogpoe ckpt
operator_socket = /run/ogpoe.sock
)";
  RuntimeConfig c;
  ConfigError e;
  ASSERT_TRUE(parse_config(text, c, e)) << e.message;
  EXPECT_EQ(c.period_us, 500u);
  EXPECT_EQ(c.realtime, RealtimeMode::Enforce);
  EXPECT_EQ(c.rt_priority, 90);
  EXPECT_EQ(c.rt_cpu, -1);
  EXPECT_EQ(c.cpu_dma_latency_us, -1);
  EXPECT_EQ(c.joints, 3);
  EXPECT_EQ(c.joint_kind[1], JointKind::Rotation);
  EXPECT_DOUBLE_EQ(c.home[2], -0.1);
  EXPECT_EQ(c.saturation, LimitAction::Clamp);
  EXPECT_EQ(c.rate_limit, LimitAction::Fault);
  EXPECT_EQ(c.checkpoint_dir, "/tmp/ogpoe ckpt");
  const InitMotionConfig m = c.init_motion();
  EXPECT_DOUBLE_EQ(m.translation_amplitude_m, 2.5e-3);
  EXPECT_NEAR(m.rotation_amplitude_rad, 0.0872664626, 1e-9);
  const SafetyLimits s = c.safety_limits();
  EXPECT_DOUBLE_EQ(s.max_rate_per_s[0], 0.01);
  EXPECT_EQ(s.saturation, LimitAction::Clamp);
}

TEST(Config, EmptyTextKeepsTheDefaults) {
  RuntimeConfig c;
  ConfigError e;
  ASSERT_TRUE(parse_config("\n# nothing\n   \n", c, e));
  EXPECT_EQ(c.period_us, 1000u);
  EXPECT_EQ(c.n_init, 50);
  EXPECT_DOUBLE_EQ(c.init_translation_amplitude_mm, 2.5);
  EXPECT_DOUBLE_EQ(c.init_rotation_amplitude_deg, 5.0);
}

TEST(Config, UnknownKeyNamesTheLine) {
  EXPECT_EQ(parse_error("period_us = 1000\n\nperiod_ms = 1\n"), "line 3: unknown key 'period_ms'");
}

TEST(Config, BadValuesNameTheLineAndTheExpectation) {
  EXPECT_EQ(parse_error("period_us = fast\n"),
            "line 1: bad value 'fast' for period_us: expected an integer in [10, 1000000]");
  EXPECT_EQ(parse_error("# x\nrt_priority = 100\n"),
            "line 2: bad value '100' for rt_priority: expected an integer in [1, 99]");
  EXPECT_EQ(parse_error("realtime = maybe\n"),
            "line 1: bad value 'maybe' for realtime: expected 'enforce' or 'best-effort'");
  EXPECT_EQ(parse_error("saturation = ignore\n"),
            "line 1: bad value 'ignore' for saturation: expected 'fault' or 'clamp'");
  EXPECT_EQ(parse_error("n_init = 12abc\n"),
            "line 1: bad value '12abc' for n_init: expected an integer in [1, 100000]");
  EXPECT_EQ(
      parse_error("init_rotation_amplitude_deg = nan\n"),
      "line 1: bad value 'nan' for init_rotation_amplitude_deg: expected a number in [0, 180]");
}

TEST(Config, ListsNeedOneEntryPerJoint) {
  EXPECT_EQ(parse_error("joints = 2\nhome = 1, 2, 3\n").substr(0, 40),
            "line 2: bad value '1, 2, 3' for home: ex");
  EXPECT_NE(parse_error("joints = 2\nmax_rate = 1,\n"), "");
  EXPECT_NE(parse_error("joints = 2\njoint_kinds = translation, prismatic\n").find("line 2"),
            std::string::npos);
  EXPECT_EQ(parse_error("home = 0,0,0,0,0,0\njoints = 3\n"),
            "line 2: 'joints' must come before the per-joint lists");
}

TEST(Config, MalformedAndDuplicateLines) {
  EXPECT_EQ(parse_error("period_us 1000\n"),
            "line 1: expected 'key = value', got 'period_us 1000'");
  EXPECT_EQ(parse_error(" = 3\n"), "line 1: missing key before '='");
  EXPECT_EQ(parse_error("n_new = 5\nn_new = 6\n"), "line 2: duplicate key 'n_new'");
}

TEST(Config, CrossKeyChecks) {
  EXPECT_EQ(parse_error("n_init = 5\nn_new = 10\n"), "n_init (5) must be >= n_new (10)");
  EXPECT_EQ(parse_error("joints = 1\nmin_position = 1\nmax_position = 0\n"),
            "joint 0: min_position must be < max_position");
  EXPECT_EQ(parse_error("joints = 1\nhome = 5\n"), "joint 0: home lies outside the joint limits");
  // Issue 15, item 2: the trainer may never outrank the loop or share its CPU.
  EXPECT_EQ(parse_error("rt_priority = 80\ntrainer_priority = 80\n"),
            "trainer_priority (80) must be below rt_priority (80): the RT loop must outrank the "
            "trainer");
  EXPECT_EQ(parse_error("rt_cpu = 1\ntrainer_cpu = 1\n"),
            "trainer_cpu (1) must differ from rt_cpu: training would preempt or delay the loop");
  EXPECT_EQ(parse_error("trainer_priority = 40\ntrainer_cpu = 0\n"), "");
}

// Issue 15, items 2 and 8: the trainer is a normal thread unless configured, and a run of
// overruns is a fault by default.
TEST(Config, TrainerAndOverrunDefaults) {
  const RuntimeConfig c;
  EXPECT_EQ(c.trainer_priority, 0) << "SCHED_OTHER: it must not starve the kernel's threads";
  EXPECT_EQ(c.trainer_cpu, -1);
  EXPECT_EQ(c.max_consecutive_overruns, 50u);
}

TEST(Config, TrackerLossPolicy) {
  RuntimeConfig c;
  ConfigError e;
  EXPECT_FALSE(c.tracker_loss_hold) << "a lost tracker is a fault unless configured";
  EXPECT_TRUE(c.safety_limits().tracker_stale_faults);
  ASSERT_TRUE(parse_config("tracker_loss = hold\ntracker_hold_timeout_ms = 0\n", c, e))
      << e.message;
  EXPECT_TRUE(c.tracker_loss_hold);
  EXPECT_EQ(c.tracker_hold_timeout_ms, 0);
  EXPECT_FALSE(c.safety_limits().tracker_stale_faults) << "the RT loop supervises the tracker";
  EXPECT_EQ(parse_error("tracker_loss = retry\n"),
            "line 1: bad value 'retry' for tracker_loss: expected 'fault' or 'hold'");
}

TEST(Config, ParseAllReportsEveryProblem) {
  RuntimeConfig c;
  std::vector<ConfigError> errors;
  EXPECT_FALSE(parse_config_all(
      "bogus = 1\nperiod_us = 0\nrt_priority = 20\ntrainer_priority = 30\nn_init = 5\n"
      "n_new = 9\n",
      c, errors));
  ASSERT_EQ(errors.size(), 4u);
  EXPECT_EQ(errors[0].message, "line 1: unknown key 'bogus'");
  EXPECT_EQ(errors[1].line, 2);
  EXPECT_NE(errors[2].message.find("trainer_priority (30) must be below rt_priority (20)"),
            std::string::npos);
  EXPECT_NE(errors[3].message.find("n_init (5) must be >= n_new (9)"), std::string::npos);
  // parse_config reports the first of them.
  ConfigError first;
  RuntimeConfig c2;
  EXPECT_FALSE(parse_config("bogus = 1\nperiod_us = 0\n", c2, first));
  EXPECT_EQ(first.message, "line 1: unknown key 'bogus'");
}

TEST(Config, MissingFileIsAnError) {
  RuntimeConfig c;
  ConfigError e;
  EXPECT_FALSE(load_config_file("/nonexistent/ogpoe.conf", c, e));
  EXPECT_EQ(e.line, 0);
  EXPECT_EQ(e.message, "cannot read config file '/nonexistent/ogpoe.conf'");
}

}  // namespace
}  // namespace ogpoe::runtime
