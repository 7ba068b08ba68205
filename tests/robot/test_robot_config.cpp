// ogpoe-robot's configuration (runtime/robot/robot_config.hpp): the example parses, every
// problem of a bad file is reported in file order, the cross-checks between the rig's keys and
// the runtime's, the drive table and the trajectory CSV.
#include "robot_config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace ogpoe::robot {
namespace {

using runtime::ConfigError;

std::string read(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::vector<ConfigError> problems(const std::string& text, RobotConfig* out = nullptr) {
  RobotConfig c = default_robot_config();
  std::vector<ConfigError> e;
  parse_robot_config(text, c, e);
  if (out != nullptr) *out = c;
  return e;
}

bool mentions(const std::vector<ConfigError>& e, const std::string& what) {
  for (const ConfigError& x : e)
    if (x.message.find(what) != std::string::npos) return true;
  return false;
}

TEST(RobotConfig, TheExampleParsesAndSetsTheRig) {
  RobotConfig c;
  const auto e = problems(read(OGPOE_SOURCE_DIR "/runtime/robot/robot.conf"), &c);
  for (const ConfigError& x : e) ADD_FAILURE() << x.message;
  EXPECT_EQ(c.can_interface, "can0");
  EXPECT_EQ(c.tracker_device, "/dev/ttyUSB0");
  EXPECT_EQ(c.runtime.realtime, runtime::RealtimeMode::Enforce);
  EXPECT_EQ(c.runtime.n_new, 1);
  EXPECT_EQ(c.predict_model, PredictModel::Hybrid);
  // The example's drive table is the CTR table of the HAL (the simulated drives use it too).
  hal::canopen::JointScale s[kRobotJoints];
  c.joint_scales(s);
  for (int j = 0; j < kRobotJoints; ++j) {
    const hal::canopen::JointScale& t = hal::canopen::kCtrJointTable[j];
    EXPECT_EQ(s[j].node_id, t.node_id) << j;
    EXPECT_NEAR(s[j].counts_per_unit, t.counts_per_unit, 1e-4 * t.counts_per_unit) << j;
    EXPECT_NEAR(s[j].min_unit, t.min_unit, 1e-6) << j;
    EXPECT_NEAR(s[j].max_unit, t.max_unit, 1e-6) << j;
  }
}

TEST(RobotConfig, DefaultsWithATrackerDevicePass) {
  EXPECT_TRUE(problems("tracker_device = /dev/ttyS0\n").empty());
  EXPECT_TRUE(mentions(problems(""), "tracker_device is required"));
}

TEST(RobotConfig, EveryProblemIsReportedInFileOrderCrossChecksLast) {
  const std::string text =
      "tracker_baud = 12345\n"   // 1: a rig key's range
      "bogus = 1\n"              // 2: unknown (runtime parser)
      "rt_priority = 30\n"       // 3
      "trainer_priority = 40\n"  // 4: cross-check against 3
      "can_node_ids = 1, 2, 3, 3, 5, 6\n"
      "n_init = 500\n"
      "n_new = 5\n"
      "period_us = 1000\n"
      "period_us = 2000\n"  // 9: duplicate runtime key
      "lambda = 1\n"
      "lambda = 2\n";  // 11: duplicate rig key
  const auto e = problems(text);
  ASSERT_GE(e.size(), 9u);
  EXPECT_EQ(e[0].line, 1);
  EXPECT_NE(e[0].message.find("tracker_baud"), std::string::npos);
  EXPECT_EQ(e[1].line, 2);
  EXPECT_NE(e[1].message.find("unknown key 'bogus'"), std::string::npos);
  EXPECT_EQ(e[2].line, 9);
  EXPECT_EQ(e[3].line, 11);
  for (std::size_t i = 4; i < e.size(); ++i) EXPECT_EQ(e[i].line, 0) << e[i].message;
  EXPECT_TRUE(mentions(e, "trainer_priority (40) must be below rt_priority (30)"));
  EXPECT_TRUE(mentions(e, "node 3 is listed twice"));
  EXPECT_TRUE(mentions(e, "n_init (500) exceeds the model's batch capacity (200)"));
  EXPECT_TRUE(mentions(e, "n_new = 5"));
  EXPECT_TRUE(mentions(e, "tracker_device is required"));
}

TEST(RobotConfig, CrossChecksOfTheRig) {
  const std::string dev = "tracker_device = /dev/ttyS0\n";
  EXPECT_TRUE(mentions(problems(dev + "joints = 5\n"), "the CTR learner has 6 joints"));
  EXPECT_TRUE(mentions(
      problems(dev + "joint_kinds = rotation, translation, translation, rotation, rotation, "
                     "rotation\n"),
      "3 translations, then 3 rotations"));
  EXPECT_TRUE(mentions(problems(dev + "pdo_timeout_ms = 20\n"), "must exceed joint_stale_ms"));
  EXPECT_TRUE(mentions(problems(dev + "period_us = 20000\npdo_timeout_ms = 60\n"),
                       "at least 4 loop periods"));
  EXPECT_TRUE(mentions(problems(dev + "trajectory = file\n"), "needs trajectory_file"));
  EXPECT_TRUE(mentions(problems(dev + "trajectory_file = x.csv\n"), "set trajectory = file"));
  EXPECT_TRUE(mentions(problems(dev + "can_interface = a_name_far_too_long\n"), "can_interface"));
  EXPECT_TRUE(mentions(problems(dev + "trainer_cpu = 1\nrt_cpu = 1\n"), "must differ from rt_cpu"));
  EXPECT_TRUE(mentions(problems(dev + "predict_model = gp\n"), "'learned' or 'hybrid'"));
  EXPECT_TRUE(mentions(problems(dev + "predict_every_tick = maybe\n"), "'yes' or 'no'"));
  EXPECT_TRUE(mentions(problems(dev + "tracker_base_mm = 1, 2\n"), "list of 3 numbers"));
}

TEST(RobotConfig, RigKeysSetTheirFields) {
  RobotConfig c;
  const auto e = problems(
      "tracker_device = /dev/pts/3\ncan_interface = vcan0\ncan_node_ids = 11, 12, 13, 14, 15, 16\n"
      "zero_offset_counts = 1, -2, 3, -4, 5, -6\npredict_model = learned\nlambda = 2.5\n"
      "forgetting = 1\nmax_iterations = 7\npasses = 1\nsettle_ms = 5\n"
      "predict_every_tick = no\ntracker_base_mm = 1, 2, 3\n",
      &c);
  ASSERT_TRUE(e.empty()) << e.front().message;
  EXPECT_EQ(c.can_interface, "vcan0");
  EXPECT_EQ(c.node_id[5], 16);
  EXPECT_EQ(c.zero_offset_counts[3], -4);
  EXPECT_EQ(c.predict_model, PredictModel::Learned);
  EXPECT_DOUBLE_EQ(c.lambda, 2.5);
  EXPECT_DOUBLE_EQ(c.forgetting, 1.0);
  EXPECT_EQ(c.max_iterations, 7);
  EXPECT_EQ(c.passes, 1);
  EXPECT_FALSE(c.predict_every_tick);
  EXPECT_DOUBLE_EQ(c.tracker_base_mm[2], 3.0);
  hal::canopen::JointScale s[kRobotJoints];
  c.joint_scales(s);
  EXPECT_EQ(s[0].node_id, 11);
  EXPECT_EQ(s[1].zero_offset_counts, -2);
}

TEST(RobotConfig, TrajectoryCsv) {
  const std::string path = testing::TempDir() + "ogpoe_robot_traj.csv";
  RobotConfig c = default_robot_config();
  std::vector<std::vector<double>> pts;
  std::string err;
  {
    std::ofstream f(path);
    f << "# beta1, beta2, beta3, alpha1, alpha2, alpha3\n"
         "-0.28, -0.20, -0.09, 0, 0.1, -0.1\n\n"
         "-0.29, -0.21, -0.095, 0.5, 0, 0  # comment\n";
  }
  ASSERT_TRUE(load_trajectory_csv(path, c, pts, err)) << err;
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_DOUBLE_EQ(pts[1][3], 0.5);
  c.trajectory_points = 1;  // at most this many
  ASSERT_TRUE(load_trajectory_csv(path, c, pts, err));
  EXPECT_EQ(pts.size(), 1u);
  c.trajectory_points = 100;
  {
    std::ofstream f(path);
    f << "-0.28, -0.20, -0.09, 0, 0.1\n";
  }
  EXPECT_FALSE(load_trajectory_csv(path, c, pts, err));
  EXPECT_NE(err.find(":1: expected 6"), std::string::npos) << err;
  {
    std::ofstream f(path);
    f << "-0.28, -0.20, -0.09, 0, 0.1, 99\n";  // beyond the rotation limit
  }
  EXPECT_FALSE(load_trajectory_csv(path, c, pts, err));
  EXPECT_NE(err.find("within the joint limits"), std::string::npos) << err;
  {
    std::ofstream f(path);
    f << "-0.28, nan, -0.09, 0, 0.1, 0\n";
  }
  EXPECT_FALSE(load_trajectory_csv(path, c, pts, err));
  {
    std::ofstream f(path);
    f << "# nothing\n";
  }
  EXPECT_FALSE(load_trajectory_csv(path, c, pts, err));
  EXPECT_NE(err.find("no trajectory points"), std::string::npos);
  EXPECT_FALSE(load_trajectory_csv(path + ".missing", c, pts, err));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ogpoe::robot
