// ogpoe-robot's configuration: the runtime's keys (config.hpp, docs/runtime.md) plus the rig's
// (docs/deploy.md): the CAN interface and the CiA 402 drives' node ids and scaling, the NDI
// tracker's serial device and registration, the learner, the trajectory and the results file.
// One file, one `key = value` per line; every problem is reported at once (--check-config).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/runtime/config.hpp"

namespace ogpoe::robot {

inline constexpr int kRobotJoints = 6;  ///< the CTR learner's input dimension
/// The CTR learner's batch capacity (CtrLearner::kMaxBatch; robot_main.cpp asserts it): the
/// configuration library does not link the learner, so the parser can be fuzzed alone.
inline constexpr int kRobotMaxBatch = 200;

enum class PredictModel : std::uint8_t { Learned, Hybrid };
enum class TrajectorySource : std::uint8_t { Workspace, File };

struct RobotConfig {
  runtime::RuntimeConfig runtime;
  // CAN and drives (joint order of the learner: 3 tube translations [m], 3 rotations [rad])
  std::string can_interface = "can0";
  int node_id[kRobotJoints] = {1, 2, 3, 4, 5, 6};
  double counts_per_unit[kRobotJoints] = {};  ///< defaults: the CTR table (cia402_master.hpp)
  std::int32_t zero_offset_counts[kRobotJoints] = {};
  std::uint32_t heartbeat_timeout_ms = 500;
  std::uint32_t pdo_timeout_ms = 200;
  std::uint32_t sdo_timeout_ms = 100;
  std::uint32_t bring_up_timeout_ms = 10000;
  // tracker
  std::string tracker_device;
  std::uint32_t tracker_baud = 115200;
  int tracker_tool = 0;
  std::uint32_t tracker_reply_timeout_ms = 200;
  double tracker_base_mm[3] = {0.0, 0.0, -300.0};  ///< robot base in the tracker frame
  /// With tracker_loss = hold: after this long in tracker-hold the tracker's port is closed and
  /// re-opened and the client started again (repeated at this interval while holding).
  std::uint32_t tracker_reopen_ms = 2000;
  // learner
  PredictModel predict_model = PredictModel::Hybrid;  ///< what the loop's predict() serves
  double lambda = 3.75;
  double forgetting = 0.98;
  int max_iterations = 20;
  // the task: the paper's predict / move / measure / update cycle over joint-space points
  TrajectorySource trajectory = TrajectorySource::Workspace;
  int trajectory_points = 600;  ///< workspace: points generated; file: at most this many read
  std::string trajectory_file;  ///< CSV: one point per line, 6 joint positions
  int passes = 2;
  double settle_ms = 20.0;
  double speed_fraction = 0.8;     ///< ramp speed as a fraction of max_rate
  bool predict_every_tick = true;  ///< also predict at the measured joints every cycle
  std::string results_path;        ///< CSV of every measured point ("" = none)

  /// The drives' scaling table for the CiA 402 master (names and units from the CTR table).
  void joint_scales(hal::canopen::JointScale (&out)[kRobotJoints]) const noexcept;
};

/// The defaults of a CTR rig: the runtime defaults with the CTR's joint table (limits, home at
/// the middle of each range, rates) and a 1 kHz loop.
RobotConfig default_robot_config();

/// Parses `text` over `config`, appending every problem to `errors`; true if none.
bool parse_robot_config(const std::string& text, RobotConfig& config,
                        std::vector<runtime::ConfigError>& errors);
/// Reads `path` and parses it (an unreadable file is one error with line 0).
bool load_robot_config(const std::string& path, RobotConfig& config,
                       std::vector<runtime::ConfigError>& errors);

/// Reads a trajectory CSV (6 numbers per line, '#' comments); false with `error` on a bad line,
/// a point outside the joint limits or an empty file.
bool load_trajectory_csv(const std::string& path, const RobotConfig& config,
                         std::vector<std::vector<double>>& points, std::string& error);

}  // namespace ogpoe::robot
