#include "ogpoe/runtime/config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace ogpoe::runtime {

namespace config_text {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool parse_int(const std::string& v, long long lo, long long hi, long long& out) {
  if (v.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(v.c_str(), &end, 10);
  if (errno != 0 || end == v.c_str() || *end != '\0' || x < lo || x > hi) return false;
  out = x;
  return true;
}

bool parse_double(const std::string& v, double lo, double hi, double& out) {
  if (v.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(v.c_str(), &end);
  if (errno != 0 || end == v.c_str() || *end != '\0' || !std::isfinite(x) || x < lo || x > hi)
    return false;
  out = x;
  return true;
}

std::vector<std::string> split_list(const std::string& v) {
  std::vector<std::string> items;
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, ',')) items.push_back(trim(item));
  if (!v.empty() && v.back() == ',') items.push_back({});
  return items;
}

}  // namespace config_text

namespace {

using namespace config_text;

constexpr double kPi = 3.14159265358979323846;

using Setter = config_text::Setter<RuntimeConfig>;

Setter list_key(double (RuntimeConfig::*field)[kMaxJoints], double lo, double hi) {
  return [field, lo, hi](const std::string& v, RuntimeConfig& c) -> std::string {
    const auto items = split_list(v);
    std::ostringstream expect;
    expect << "a comma-separated list of " << c.joints << " numbers in [" << lo << ", " << hi
           << "] (one per joint)";
    if (static_cast<int>(items.size()) != c.joints) return expect.str();
    double parsed[kMaxJoints] = {};
    for (std::size_t i = 0; i < items.size(); ++i)
      if (!parse_double(items[i], lo, hi, parsed[i])) return expect.str();
    for (std::size_t i = 0; i < items.size(); ++i) (c.*field)[i] = parsed[i];
    return {};
  };
}

Setter action_key(LimitAction RuntimeConfig::*field) {
  return [field](const std::string& v, RuntimeConfig& c) -> std::string {
    if (v == "fault") {
      c.*field = LimitAction::Fault;
    } else if (v == "clamp") {
      c.*field = LimitAction::Clamp;
    } else {
      return "'fault' or 'clamp'";
    }
    return {};
  };
}

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> table = {
      {"period_us", int_key(&RuntimeConfig::period_us, 10, 1000000)},
      {"realtime",
       [](const std::string& v, RuntimeConfig& c) -> std::string {
         if (v == "enforce") {
           c.realtime = RealtimeMode::Enforce;
         } else if (v == "best-effort") {
           c.realtime = RealtimeMode::BestEffort;
         } else {
           return "'enforce' or 'best-effort'";
         }
         return {};
       }},
      {"rt_priority", int_key(&RuntimeConfig::rt_priority, 1, 99)},
      {"rt_cpu", int_key(&RuntimeConfig::rt_cpu, -1, 1023)},
      {"max_consecutive_overruns", int_key(&RuntimeConfig::max_consecutive_overruns, 0, 1000000)},
      {"trainer_priority", int_key(&RuntimeConfig::trainer_priority, 0, 98)},
      {"trainer_cpu", int_key(&RuntimeConfig::trainer_cpu, -1, 1023)},
      {"cpu_dma_latency_us", int_key(&RuntimeConfig::cpu_dma_latency_us, -1, 1000000)},
      {"n_init", int_key(&RuntimeConfig::n_init, 1, 100000)},
      {"n_new", int_key(&RuntimeConfig::n_new, 1, 100000)},
      {"init_timeout_ms", int_key(&RuntimeConfig::init_timeout_ms, 1, 3600000)},
      {"max_model_lag_ms", int_key(&RuntimeConfig::max_model_lag_ms, 0, 3600000)},
      {"joints",
       [](const std::string& v, RuntimeConfig& c) -> std::string {
         long long x = 0;
         if (!parse_int(v, 1, kMaxJoints, x))
           return "an integer in [1, " + std::to_string(kMaxJoints) + "]";
         c.joints = static_cast<int>(x);
         return {};
       }},
      {"joint_kinds",
       [](const std::string& v, RuntimeConfig& c) -> std::string {
         const auto items = split_list(v);
         const std::string expect = "a comma-separated list of " + std::to_string(c.joints) +
                                    " joint kinds, each 'translation' or 'rotation'";
         if (static_cast<int>(items.size()) != c.joints) return expect;
         for (std::size_t i = 0; i < items.size(); ++i) {
           if (items[i] == "translation") {
             c.joint_kind[i] = JointKind::Translation;
           } else if (items[i] == "rotation") {
             c.joint_kind[i] = JointKind::Rotation;
           } else {
             return expect;
           }
         }
         return {};
       }},
      {"home", list_key(&RuntimeConfig::home, -1e6, 1e6)},
      {"init_translation_amplitude_mm",
       double_key(&RuntimeConfig::init_translation_amplitude_mm, 0.0, 100.0)},
      {"init_rotation_amplitude_deg",
       double_key(&RuntimeConfig::init_rotation_amplitude_deg, 0.0, 180.0)},
      {"init_dwell_ms", int_key(&RuntimeConfig::init_dwell_ms, 0, 60000)},
      {"init_seed", int_key(&RuntimeConfig::init_seed, 0, 0x7FFFFFFFFFFFFFFFLL)},
      {"init_speed_fraction", double_key(&RuntimeConfig::init_speed_fraction, 1e-6, 1.0)},
      {"min_position", list_key(&RuntimeConfig::min_position, -1e6, 1e6)},
      {"max_position", list_key(&RuntimeConfig::max_position, -1e6, 1e6)},
      {"max_rate", list_key(&RuntimeConfig::max_rate, 1e-12, 1e6)},
      {"saturation", action_key(&RuntimeConfig::saturation)},
      {"rate_limit", action_key(&RuntimeConfig::rate_limit)},
      {"tracker_stale_ms", int_key(&RuntimeConfig::tracker_stale_ms, 1, 60000)},
      {"joint_stale_ms", int_key(&RuntimeConfig::joint_stale_ms, 1, 60000)},
      {"tracker_loss",
       [](const std::string& v, RuntimeConfig& c) -> std::string {
         if (v == "fault") {
           c.tracker_loss_hold = false;
         } else if (v == "hold") {
           c.tracker_loss_hold = true;
         } else {
           return "'fault' or 'hold'";
         }
         return {};
       }},
      {"tracker_hold_timeout_ms", int_key(&RuntimeConfig::tracker_hold_timeout_ms, 0, 86400000)},
      // Below the joint history's span (128 cycles: 128 ms at 1 kHz; runtime.md).
      {"tracker_latency_us", int_key(&RuntimeConfig::tracker_latency_us, 0, 100000)},
      {"checkpoint_dir", string_key(&RuntimeConfig::checkpoint_dir)},
      {"checkpoint_period_s", double_key(&RuntimeConfig::checkpoint_period_s, 0.0, 1e6)},
      {"checkpoint_keep", int_key(&RuntimeConfig::checkpoint_keep, 1, 1000)},
      {"telemetry_path", string_key(&RuntimeConfig::telemetry_path)},
      {"operator_socket", string_key(&RuntimeConfig::operator_socket)},
      {"stop_hold_cycles", int_key(&RuntimeConfig::stop_hold_cycles, 0, 1000000)},
  };
  return table;
}

}  // namespace

SafetyLimits RuntimeConfig::safety_limits() const noexcept {
  SafetyLimits s;
  s.joints = joints;
  for (int j = 0; j < kMaxJoints; ++j) {
    s.min_position[j] = min_position[j];
    s.max_position[j] = max_position[j];
    s.max_rate_per_s[j] = max_rate[j];
  }
  s.tracker_stale_ns = tracker_stale_ms * 1000000;
  s.tracker_stale_faults = !tracker_loss_hold;
  s.joint_stale_ns = joint_stale_ms * 1000000;
  s.saturation = saturation;
  s.rate = rate_limit;
  return s;
}

InitMotionConfig RuntimeConfig::init_motion() const noexcept {
  InitMotionConfig m;
  m.joints = joints;
  for (int j = 0; j < kMaxJoints; ++j) {
    m.kind[j] = joint_kind[j];
    m.home[j] = home[j];
    m.speed_per_s[j] = max_rate[j] * init_speed_fraction;
  }
  m.translation_amplitude_m = init_translation_amplitude_mm * 1e-3;
  m.rotation_amplitude_rad = init_rotation_amplitude_deg * kPi / 180.0;
  m.dwell_ns = init_dwell_ms * 1000000;
  m.seed = init_seed;
  return m;
}

bool parse_config_all(const std::string& text, RuntimeConfig& config,
                      std::vector<ConfigError>& errors) {
  const std::size_t errors_before = errors.size();
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  std::set<std::string> seen;
  const auto fail = [&errors](int line, const std::string& msg) {
    ConfigError e;
    e.line = line;
    e.message = (line > 0 ? "line " + std::to_string(line) + ": " : std::string()) + msg;
    errors.push_back(e);
  };
  // `joints` sizes every list: it must come before them.
  bool list_seen = false;
  while (std::getline(in, raw)) {
    ++line_no;
    std::string line = raw;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (line.empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      fail(line_no, "expected 'key = value', got '" + line + "'");
      continue;
    }
    const std::string key = trim(line.substr(0, eq));
    const std::string value = trim(line.substr(eq + 1));
    if (key.empty()) {
      fail(line_no, "missing key before '='");
      continue;
    }
    const auto it = setters().find(key);
    if (it == setters().end()) {
      fail(line_no, "unknown key '" + key + "'");
      continue;
    }
    if (!seen.insert(key).second) {
      fail(line_no, "duplicate key '" + key + "'");
      continue;
    }
    if (key == "joints" && list_seen) {
      fail(line_no, "'joints' must come before the per-joint lists");
      continue;
    }
    if (key == "home" || key == "min_position" || key == "max_position" || key == "max_rate" ||
        key == "joint_kinds")
      list_seen = true;
    const std::string expected = it->second(value, config);
    if (!expected.empty())
      fail(line_no, "bad value '" + value + "' for " + key + ": expected " + expected);
  }
  // Cross-key checks: every one is reported (--check-config lists all problems at once).
  if (config.trainer_priority >= config.rt_priority)
    fail(0, "trainer_priority (" + std::to_string(config.trainer_priority) +
                ") must be below rt_priority (" + std::to_string(config.rt_priority) +
                "): the RT loop must outrank the trainer");
  if (config.trainer_cpu >= 0 && config.trainer_cpu == config.rt_cpu)
    fail(0, "trainer_cpu (" + std::to_string(config.trainer_cpu) +
                ") must differ from rt_cpu: training would preempt or delay the loop");
  if (config.n_init < config.n_new)
    fail(0, "n_init (" + std::to_string(config.n_init) + ") must be >= n_new (" +
                std::to_string(config.n_new) + ")");
  for (int j = 0; j < config.joints; ++j) {
    if (config.min_position[j] >= config.max_position[j]) {
      fail(0, "joint " + std::to_string(j) + ": min_position must be < max_position");
    } else if (config.home[j] < config.min_position[j] || config.home[j] > config.max_position[j]) {
      fail(0, "joint " + std::to_string(j) + ": home lies outside the joint limits");
    }
  }
  return errors.size() == errors_before;
}

bool parse_config(const std::string& text, RuntimeConfig& config, ConfigError& error) {
  std::vector<ConfigError> errors;
  if (parse_config_all(text, config, errors)) return true;
  error = errors.front();
  return false;
}

bool read_text_file(const std::string& path, std::string& text, ConfigError& error) {
  std::ifstream f(path);
  if (!f) {
    error.line = 0;
    error.message = "cannot read config file '" + path + "'";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  text = ss.str();
  return true;
}

bool load_config_file(const std::string& path, RuntimeConfig& config, ConfigError& error) {
  std::string text;
  return read_text_file(path, text, error) && parse_config(text, config, error);
}

}  // namespace ogpoe::runtime
