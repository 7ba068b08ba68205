#include "robot_config.hpp"

#include <net/if.h>  // IFNAMSIZ

#include <algorithm>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "ogpoe/ctr/design.hpp"
#include "ogpoe/ctr/trajectory.hpp"

namespace ogpoe::robot {

namespace {

using runtime::ConfigError;
using namespace runtime::config_text;
namespace co = hal::canopen;

using Setter = runtime::config_text::Setter<RobotConfig>;

template <typename T, std::size_t N>
Setter number_list_key(T (RobotConfig::*field)[N], double lo, double hi, bool integer) {
  return [field, lo, hi, integer](const std::string& v, RobotConfig& c) -> std::string {
    const auto items = split_list(v);
    std::ostringstream expect;
    expect << "a comma-separated list of " << N << (integer ? " integers" : " numbers") << " in ["
           << lo << ", " << hi << "]";
    if (items.size() != N) return expect.str();
    T parsed[N] = {};
    for (std::size_t i = 0; i < N; ++i) {
      if (integer) {
        long long x = 0;
        if (!parse_int(items[i], static_cast<long long>(lo), static_cast<long long>(hi), x))
          return expect.str();
        parsed[i] = static_cast<T>(x);
      } else {
        double x = 0;
        if (!parse_double(items[i], lo, hi, x)) return expect.str();
        parsed[i] = static_cast<T>(x);
      }
    }
    for (std::size_t i = 0; i < N; ++i) (c.*field)[i] = parsed[i];
    return {};
  };
}

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> table = {
      {"can_interface", string_key(&RobotConfig::can_interface)},
      {"can_node_ids", number_list_key(&RobotConfig::node_id, 1, co::kMaxNodeId, true)},
      {"counts_per_unit", number_list_key(&RobotConfig::counts_per_unit, 1e-6, 1e12, false)},
      {"zero_offset_counts",
       number_list_key(&RobotConfig::zero_offset_counts, -2147483647.0, 2147483647.0, true)},
      {"heartbeat_timeout_ms", int_key(&RobotConfig::heartbeat_timeout_ms, 10, 60000)},
      {"pdo_timeout_ms", int_key(&RobotConfig::pdo_timeout_ms, 2, 60000)},
      {"sdo_timeout_ms", int_key(&RobotConfig::sdo_timeout_ms, 1, 60000)},
      {"bring_up_timeout_ms", int_key(&RobotConfig::bring_up_timeout_ms, 100, 600000)},
      {"tracker_device", string_key(&RobotConfig::tracker_device)},
      {"tracker_baud",
       [](const std::string& v, RobotConfig& c) -> std::string {
         static const long long kRates[] = {9600,  14400,  19200,  38400,
                                            57600, 115200, 230400, 921600};
         long long x = 0;
         if (parse_int(v, 1, 10000000, x))
           for (long long r : kRates)
             if (r == x) {
               c.tracker_baud = static_cast<std::uint32_t>(x);
               return {};
             }
         return "one of the NDI rates 9600, 14400, 19200, 38400, 57600, 115200, 230400, 921600";
       }},
      {"tracker_tool", int_key(&RobotConfig::tracker_tool, 0, 3)},
      {"tracker_reply_timeout_ms", int_key(&RobotConfig::tracker_reply_timeout_ms, 10, 60000)},
      {"tracker_reopen_ms", int_key(&RobotConfig::tracker_reopen_ms, 100, 600000)},
      {"tracker_base_mm", number_list_key(&RobotConfig::tracker_base_mm, -1e4, 1e4, false)},
      {"predict_model",
       [](const std::string& v, RobotConfig& c) -> std::string {
         if (v == "learned") {
           c.predict_model = PredictModel::Learned;
         } else if (v == "hybrid") {
           c.predict_model = PredictModel::Hybrid;
         } else {
           return "'learned' or 'hybrid'";
         }
         return {};
       }},
      {"lambda", double_key(&RobotConfig::lambda, 1e-6, 1e6)},
      {"forgetting", double_key(&RobotConfig::forgetting, 0.5, 1.0)},
      {"max_iterations", int_key(&RobotConfig::max_iterations, 0, 1000)},
      {"trajectory",
       [](const std::string& v, RobotConfig& c) -> std::string {
         if (v == "workspace") {
           c.trajectory = TrajectorySource::Workspace;
         } else if (v == "file") {
           c.trajectory = TrajectorySource::File;
         } else {
           return "'workspace' or 'file'";
         }
         return {};
       }},
      {"trajectory_points", int_key(&RobotConfig::trajectory_points, 1, 1000000)},
      {"trajectory_file", string_key(&RobotConfig::trajectory_file)},
      {"passes", int_key(&RobotConfig::passes, 1, 1000)},
      {"settle_ms", double_key(&RobotConfig::settle_ms, 0.0, 60000.0)},
      {"speed_fraction", double_key(&RobotConfig::speed_fraction, 1e-3, 1.0)},
      {"results_path", string_key(&RobotConfig::results_path)},
      {"predict_every_tick",
       [](const std::string& v, RobotConfig& c) -> std::string {
         if (v == "yes" || v == "true" || v == "1") {
           c.predict_every_tick = true;
         } else if (v == "no" || v == "false" || v == "0") {
           c.predict_every_tick = false;
         } else {
           return "'yes' or 'no'";
         }
         return {};
       }},
  };
  return table;
}

void add(std::vector<ConfigError>& errors, int line, const std::string& msg) {
  ConfigError e;
  e.line = line;
  e.message = (line > 0 ? "line " + std::to_string(line) + ": " : std::string()) + msg;
  errors.push_back(e);
}

// The checks that tie the rig's keys to the runtime's.
void cross_check(const RobotConfig& c, std::vector<ConfigError>& errors) {
  const runtime::RuntimeConfig& r = c.runtime;
  if (r.joints != kRobotJoints)
    add(errors, 0,
        "joints = " + std::to_string(r.joints) + ": the CTR learner has " +
            std::to_string(kRobotJoints) + " joints (3 translations, 3 rotations)");
  for (int j = 0; j < kRobotJoints && j < r.joints; ++j) {
    const runtime::JointKind want =
        j < 3 ? runtime::JointKind::Translation : runtime::JointKind::Rotation;
    if (r.joint_kind[j] != want)
      add(errors, 0,
          "joint " + std::to_string(j) + ": joint_kinds must be 3 translations, then 3 rotations");
  }
  std::set<int> ids;
  for (int id : c.node_id)
    if (!ids.insert(id).second)
      add(errors, 0, "can_node_ids: node " + std::to_string(id) + " is listed twice");
  if (c.can_interface.empty() || c.can_interface.size() >= IFNAMSIZ)
    add(errors, 0,
        "can_interface must name a network interface (1.." + std::to_string(IFNAMSIZ - 1) +
            " characters)");
  if (c.tracker_device.empty()) add(errors, 0, "tracker_device is required (e.g. /dev/ttyUSB0)");
  constexpr int cap = kRobotMaxBatch;
  if (r.n_init > cap)
    add(errors, 0,
        "n_init (" + std::to_string(r.n_init) + ") exceeds the model's batch capacity (" +
            std::to_string(cap) + ")");
  if (r.n_new != 1)
    add(errors, 0,
        "n_new = " + std::to_string(r.n_new) +
            ": the predict / move / measure / update cycle trains on each measurement (n_new = 1)");
  // The master sends one SYNC per loop period; the drives' PDO supervision must span several.
  const std::uint64_t period_ms_x4 = 4ULL * r.period_us / 1000ULL;
  if (c.pdo_timeout_ms < period_ms_x4)
    add(errors, 0,
        "pdo_timeout_ms (" + std::to_string(c.pdo_timeout_ms) +
            ") must span at least 4 loop periods (" + std::to_string(period_ms_x4) + " ms)");
  if (static_cast<std::int64_t>(c.pdo_timeout_ms) <= r.joint_stale_ms)
    add(errors, 0,
        "pdo_timeout_ms (" + std::to_string(c.pdo_timeout_ms) + ") must exceed joint_stale_ms (" +
            std::to_string(r.joint_stale_ms) +
            "): the loop holds on stale joints before the master faults");
  if (c.trajectory == TrajectorySource::File && c.trajectory_file.empty())
    add(errors, 0, "trajectory = file needs trajectory_file");
  if (c.trajectory == TrajectorySource::Workspace && !c.trajectory_file.empty())
    add(errors, 0, "trajectory_file is set but trajectory = workspace (set trajectory = file)");
  if (r.period_us % 1000 != 0 && r.period_us > 1000)
    add(errors, 0, "period_us must be a whole number of milliseconds above 1 ms");
}

}  // namespace

void RobotConfig::joint_scales(co::JointScale (&out)[kRobotJoints]) const noexcept {
  for (int j = 0; j < kRobotJoints; ++j) {
    co::JointScale s = co::kCtrJointTable[j];
    s.node_id = static_cast<std::uint8_t>(node_id[j]);
    s.counts_per_unit = counts_per_unit[j];
    s.zero_offset_counts = zero_offset_counts[j];
    s.min_unit = runtime.min_position[j];
    s.max_unit = runtime.max_position[j];
    out[j] = s;
  }
}

RobotConfig default_robot_config() {
  RobotConfig c;
  runtime::RuntimeConfig& r = c.runtime;
  r.joints = kRobotJoints;
  r.n_init = ctr::kInitialSamples;
  r.n_new = 1;
  r.tracker_stale_ms = 100;  // a 40 Hz tracker: a frame every 25 ms
  r.joint_stale_ms = 20;
  const ctr::JointVector home = ctr::rucker2010_home();
  for (int j = 0; j < kRobotJoints; ++j) {
    const co::JointScale& s = co::kCtrJointTable[j];
    c.node_id[j] = s.node_id;
    c.counts_per_unit[j] = s.counts_per_unit;
    c.zero_offset_counts[j] = s.zero_offset_counts;
    r.min_position[j] = s.min_unit;
    r.max_position[j] = s.max_unit;
    r.home[j] = home(j);
    r.max_rate[j] = j < 3 ? 0.05 : 3.0;  // 50 mm/s per carriage, 3 rad/s per rotation stage
  }
  return c;
}

bool parse_robot_config(const std::string& text, RobotConfig& config,
                        std::vector<ConfigError>& errors) {
  const std::size_t before = errors.size();
  // The rig's keys are taken here; their lines are blanked in the runtime's text, so the
  // runtime parser sees its own keys at their original line numbers.
  std::istringstream in(text);
  std::ostringstream runtime_text;
  std::string raw;
  int line_no = 0;
  std::set<std::string> seen;
  while (std::getline(in, raw)) {
    ++line_no;
    std::string line = raw;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const auto eq = line.find('=');
    const std::string key = eq == std::string::npos ? std::string() : trim(line.substr(0, eq));
    const auto it = setters().find(key);
    if (it == setters().end()) {
      runtime_text << raw << '\n';
      continue;
    }
    runtime_text << '\n';
    const std::string value = trim(line.substr(eq + 1));
    if (!seen.insert(key).second) {
      add(errors, line_no, "duplicate key '" + key + "'");
      continue;
    }
    const std::string expected = it->second(value, config);
    if (!expected.empty())
      add(errors, line_no, "bad value '" + value + "' for " + key + ": expected " + expected);
  }
  runtime::parse_config_all(runtime_text.str(), config.runtime, errors);
  cross_check(config, errors);
  // In file order; the cross-key checks (line 0) last.
  std::stable_sort(errors.begin() + static_cast<std::ptrdiff_t>(before), errors.end(),
                   [](const ConfigError& a, const ConfigError& b) {
                     const int la = a.line > 0 ? a.line : 1 << 30,
                               lb = b.line > 0 ? b.line : 1 << 30;
                     return la < lb;
                   });
  return errors.size() == before;
}

bool load_robot_config(const std::string& path, RobotConfig& config,
                       std::vector<ConfigError>& errors) {
  std::string text;
  ConfigError e;
  if (!runtime::read_text_file(path, text, e)) {
    errors.push_back(e);
    return false;
  }
  return parse_robot_config(text, config, errors);
}

bool load_trajectory_csv(const std::string& path, const RobotConfig& config,
                         std::vector<std::vector<double>>& points, std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = "cannot read trajectory file '" + path + "'";
    return false;
  }
  points.clear();
  std::string raw;
  int line_no = 0;
  while (std::getline(f, raw) && static_cast<int>(points.size()) < config.trajectory_points) {
    ++line_no;
    const auto hash = raw.find('#');
    if (hash != std::string::npos) raw.resize(hash);
    if (trim(raw).empty()) continue;
    const auto items = split_list(trim(raw));
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (items.size() != static_cast<std::size_t>(kRobotJoints)) {
      error = where + "expected " + std::to_string(kRobotJoints) + " comma-separated positions";
      return false;
    }
    std::vector<double> q(kRobotJoints);
    for (int j = 0; j < kRobotJoints; ++j) {
      const double lo = config.runtime.min_position[j], hi = config.runtime.max_position[j];
      if (!parse_double(items[static_cast<std::size_t>(j)], lo, hi,
                        q[static_cast<std::size_t>(j)])) {
        std::ostringstream os;
        os << where << "joint " << j << ": '" << items[static_cast<std::size_t>(j)]
           << "' is not a number within the joint limits [" << lo << ", " << hi << "]";
        error = os.str();
        return false;
      }
    }
    points.push_back(q);
  }
  if (points.empty()) {
    error = path + ": no trajectory points";
    return false;
  }
  return true;
}

}  // namespace ogpoe::robot
