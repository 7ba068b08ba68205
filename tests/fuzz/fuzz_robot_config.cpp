// Fuzz target: ogpoe-robot's configuration parser (runtime/robot/robot_config.cpp), the rig's keys
// on top of the runtime's. Input: the file's text. Properties: no crash/UB; every problem has a
// message; an accepted configuration satisfies the rig's ranges and cross-checks.
#include <set>
#include <string>
#include <vector>

#include "fuzz_entry.hpp"
#include "robot_config.hpp"

namespace rb = ogpoe::robot;

OGPOE_FUZZ_TARGET(ogpoe_fuzz_robot_config) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rb::RobotConfig c = rb::default_robot_config();
  std::vector<ogpoe::runtime::ConfigError> errors;
  const bool ok = rb::parse_robot_config(text, c, errors);
  OGPOE_FUZZ_CHECK(ok == errors.empty());
  int last_line = 1;
  for (const auto& e : errors) {
    OGPOE_FUZZ_CHECK(!e.message.empty());
    const int line = e.line > 0 ? e.line : 1 << 30;  // file order, cross-checks last
    OGPOE_FUZZ_CHECK(line >= last_line);
    last_line = line;
  }
  if (!ok) return 0;
  const ogpoe::runtime::RuntimeConfig& r = c.runtime;
  OGPOE_FUZZ_CHECK(r.joints == rb::kRobotJoints);
  OGPOE_FUZZ_CHECK(r.n_new == 1 && r.n_init <= rb::kRobotMaxBatch);
  OGPOE_FUZZ_CHECK(r.trainer_priority < r.rt_priority);
  OGPOE_FUZZ_CHECK(!c.tracker_device.empty() && !c.can_interface.empty());
  OGPOE_FUZZ_CHECK(static_cast<std::int64_t>(c.pdo_timeout_ms) > r.joint_stale_ms);
  std::set<int> ids;
  for (int id : c.node_id) {
    OGPOE_FUZZ_CHECK(id >= 1 && id <= 127);
    OGPOE_FUZZ_CHECK(ids.insert(id).second);
  }
  for (double cpu : c.counts_per_unit) OGPOE_FUZZ_CHECK(cpu > 0.0);
  ogpoe::hal::canopen::JointScale s[rb::kRobotJoints];
  c.joint_scales(s);
  for (int j = 0; j < rb::kRobotJoints; ++j) OGPOE_FUZZ_CHECK(s[j].min_unit < s[j].max_unit);
  return 0;
}
