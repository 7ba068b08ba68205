// Runtime configuration and its text format (documented in docs/runtime.md):
//
//   # comment
//   key = value            one key per line; lists are comma-separated, one entry per joint
//
// Unknown keys, duplicate keys, malformed lines and out-of-range values are errors that name the
// line. Init-only (allocates: parsing uses std::string).
#pragma once

#include <cstdint>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "ogpoe/runtime/init_motion.hpp"
#include "ogpoe/runtime/io.hpp"
#include "ogpoe/runtime/safety.hpp"

namespace ogpoe::runtime {

enum class RealtimeMode : std::uint8_t { Enforce, BestEffort };

struct RuntimeConfig {
  // loop
  std::uint32_t period_us = 1000;
  RealtimeMode realtime = RealtimeMode::BestEffort;
  int rt_priority = 80;  ///< overrides kThreadTable's RT loop priority
  int rt_cpu = 1;        ///< overrides kThreadTable's RT loop CPU; -1 = no affinity
  /// Fault after this many consecutive missed deadlines (0 = never: only counted). 50 = the
  /// loop ran blind for 50 periods; a stall that long is a fault, not jitter.
  std::uint32_t max_consecutive_overruns = 50;
  /// The trainer thread: 0 = SCHED_OTHER (default: its 10-100 ms CPU-bound updates at
  /// SCHED_FIFO starve the kernel threads of their CPU -- softirq CAN delivery, RCU, kworkers --
  /// when RT throttling is off); 1..rt_priority-1 = SCHED_FIFO at that priority.
  int trainer_priority = 0;
  /// The trainer's CPU; -1 = every CPU but rt_cpu. Must differ from rt_cpu.
  int trainer_cpu = -1;
  int cpu_dma_latency_us = 0;  ///< PM QoS request held while running; -1 = leave it alone
  // model / worker
  int n_init = 50;  ///< samples collected during initialisation (the first batch)
  int n_new = 10;   ///< samples per later batch
  std::int64_t init_timeout_ms = 10000;  ///< after N_init samples: time allowed for the first model
  /// Model-lag supervision: fault (ModelStale) when a complete batch has waited this long for a
  /// published model that contains it -- a stalled trainer, or updates that keep failing
  /// (0 = off; the lag is always measured: status model_lag, StepInput::model_lag_ns).
  std::int64_t max_model_lag_ms = 0;
  // joints and initialisation motions
  int joints = 6;
  JointKind joint_kind[kMaxJoints] = {JointKind::Translation, JointKind::Translation,
                                      JointKind::Translation, JointKind::Rotation,
                                      JointKind::Rotation,    JointKind::Rotation};
  double home[kMaxJoints] = {};
  double init_translation_amplitude_mm = 2.5;
  double init_rotation_amplitude_deg = 5.0;
  std::int64_t init_dwell_ms = 20;
  std::uint64_t init_seed = 1;
  double init_speed_fraction = 0.5;  ///< init approach speed as a fraction of max_rate
  // safety
  double min_position[kMaxJoints] = {-1, -1, -1, -10, -10, -10, -1, -1};
  double max_position[kMaxJoints] = {1, 1, 1, 10, 10, 10, 1, 1};
  double max_rate[kMaxJoints] = {0.05, 0.05, 0.05, 1, 1, 1, 0.05, 0.05};  ///< [m/s] / [rad/s]
  LimitAction saturation = LimitAction::Fault;
  LimitAction rate_limit = LimitAction::Fault;
  std::int64_t tracker_stale_ms = 50;
  /// What a stale tracker does while learning: false = fault (latched, the default); true =
  /// hold position (state tracker-hold, no training, the application paused) and carry on when
  /// fresh frames come back; a fault after tracker_hold_timeout_ms (0 = hold for ever).
  bool tracker_loss_hold = false;
  std::int64_t tracker_hold_timeout_ms = 60000;
  std::int64_t joint_stale_ms = 20;
  /// The tracker's latency (measurement to the sample's edge timestamp): training samples pair
  /// the tracker with the joints interpolated at timestamp - latency (joint_history.hpp).
  std::int64_t tracker_latency_us = 0;
  // files and interfaces ("" = off)
  std::string checkpoint_dir;
  double checkpoint_period_s = 60.0;
  int checkpoint_keep = 3;
  std::string telemetry_path;
  std::string operator_socket;
  std::uint32_t stop_hold_cycles = 100;  ///< cycles of hold output after safe stop before exit

  SafetyLimits safety_limits() const noexcept;
  InitMotionConfig init_motion() const noexcept;
};

struct ConfigError {
  int line = 0;         ///< 1-based; 0 = not tied to a line (e.g. a cross-key check)
  std::string message;  ///< "line 7: unknown key 'foo'"
};

/// The value parsers behind the format, for programs that add keys of their own (ogpoe-robot).
namespace config_text {
std::string trim(const std::string& s);
/// Whole string an integer / finite number in [lo, hi].
bool parse_int(const std::string& v, long long lo, long long hi, long long& out);
bool parse_double(const std::string& v, double lo, double hi, double& out);
/// Comma-separated items, trimmed (a trailing comma gives an empty last item).
std::vector<std::string> split_list(const std::string& v);

/// A key's parser for a configuration struct C: empty on success, else what was expected.
template <class C>
using Setter = std::function<std::string(const std::string&, C&)>;

template <class C, typename T>
Setter<C> int_key(T C::*field, long long lo, long long hi) {
  return [field, lo, hi](const std::string& v, C& c) -> std::string {
    long long x = 0;
    if (!parse_int(v, lo, hi, x))
      return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    c.*field = static_cast<T>(x);
    return {};
  };
}

template <class C>
Setter<C> double_key(double C::*field, double lo, double hi) {
  return [field, lo, hi](const std::string& v, C& c) -> std::string {
    double x = 0;
    if (!parse_double(v, lo, hi, x)) {
      std::ostringstream os;
      os << "a number in [" << lo << ", " << hi << "]";
      return os.str();
    }
    c.*field = x;
    return {};
  };
}

template <class C>
Setter<C> string_key(std::string C::*field) {
  return [field](const std::string& v, C& c) -> std::string {
    c.*field = v;
    return {};
  };
}
}  // namespace config_text

/// Parses `text` over the defaults already in `config`. Returns false and fills `error` on the
/// first error; `config` is then unspecified.
bool parse_config(const std::string& text, RuntimeConfig& config, ConfigError& error);
/// Same, but goes on after an error and appends every problem (each line's, then every
/// cross-key check) to `errors` (ogpoe-robot --check-config). True if none was found.
bool parse_config_all(const std::string& text, RuntimeConfig& config,
                      std::vector<ConfigError>& errors);
/// Reads a whole file into `text` (an unreadable file is an error with line 0).
bool read_text_file(const std::string& path, std::string& text, ConfigError& error);
/// Reads and parses a file (an unreadable file is an error with line 0).
bool load_config_file(const std::string& path, RuntimeConfig& config, ConfigError& error);

}  // namespace ogpoe::runtime
