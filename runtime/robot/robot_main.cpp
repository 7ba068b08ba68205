// ogpoe-robot: the firmware-like executable for the concentric-tube robot rig (docs/deploy.md).
//
//   ogpoe-robot --config FILE [--check-config] [--ticks N]
//
// Six CiA 402 drives on a SocketCAN interface (csp mode, 1 SYNC per loop period), the NDI
// tracker on a serial device, the CTR learner (learned and hybrid OGPoE models trained side by
// side), the runtime (RT loop, trainer, telemetry, operator socket, checkpoints) and the paper's
// predict / move / measure / update cycle over a trajectory. SIGTERM / SIGINT: orderly stop
// (hold, drives disabled, final checkpoint). Exit status: 0 after an orderly end (the stop
// reason is printed), 1 on a start-up failure or a fault, 2 on a bad command line or config.
#include <time.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "ctr_learner.hpp"
#include "ogpoe/ctr/design.hpp"
#include "ogpoe/ctr/trajectory.hpp"
#include "ogpoe/hal/linux_clock.hpp"
#include "ogpoe/hal/ndi/tracker_client.hpp"
#include "ogpoe/hal/socketcan_bus.hpp"
#include "ogpoe/hal/termios_serial.hpp"
#include "ogpoe/runtime/hal_io.hpp"
#include "ogpoe/runtime/hold_keepalive.hpp"
#include "ogpoe/runtime/operator_link.hpp"
#include "ogpoe/runtime/runtime.hpp"
#include "robot_config.hpp"
#include "trajectory_app.hpp"

namespace {

using namespace ogpoe;
namespace rt = ogpoe::runtime;
namespace co = ogpoe::hal::canopen;
namespace ex = ogpoe::ctr::experiments;

constexpr const char* kUsage =
    "usage: ogpoe-robot --config FILE [--check-config] [--ticks N]\n"
    "  --config FILE    the rig's configuration (example: robot.conf, keys: docs/deploy.md)\n"
    "  --check-config   check every key, range and cross-check; exit 0, or 2 with one line per\n"
    "                   problem\n"
    "  --ticks N        stop after N loop cycles (0 = when the trajectory is done)\n";

static_assert(robot::kRobotMaxBatch == ex::CtrLearner::kMaxBatch,
              "the configuration check must know the learner's batch capacity");
static_assert(robot::kRobotJoints == ex::CtrLearner::kInputDim, "the CTR learner's joints");

constexpr int kWorkspacePoints = 600;  // ExperimentOptions::workspace_points

struct Args {
  std::string config;
  bool check = false;
  std::uint64_t ticks = 0;
};

bool parse_args(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) {
      a.config = argv[++i];
    } else if (std::strcmp(argv[i], "--check-config") == 0) {
      a.check = true;
    } else if (std::strcmp(argv[i], "--ticks") == 0 && i + 1 < argc) {
      char* end = nullptr;
      a.ticks = std::strtoull(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0') return false;
    } else {
      return false;
    }
  }
  return !a.config.empty();
}

ex::ExperimentOptions learner_options(const robot::RobotConfig& c) {
  ex::ExperimentOptions o;
  o.lambda = c.lambda;
  o.forgetting = c.forgetting;
  o.max_iterations = c.max_iterations;
  o.settle_ms = c.settle_ms;
  return o;
}

bool trajectory_points(const robot::RobotConfig& c, std::vector<ctr::JointVector>& out,
                       std::string& error) {
  out.clear();
  if (c.trajectory == robot::TrajectorySource::Workspace) {
    // The first trajectory_points of the paper's workspace trajectory (600 points, the same
    // path as ogpoe-ctr-experiments --points N).
    const int n = c.trajectory_points > kWorkspacePoints ? c.trajectory_points : kWorkspacePoints;
    out.resize(static_cast<std::size_t>(n));
    ctr::workspace_trajectory(ctr::rucker2010_design(), ctr::JointLimits{}, out.data(), n);
    out.resize(static_cast<std::size_t>(c.trajectory_points));
    return true;
  }
  std::vector<std::vector<double>> rows;
  if (!robot::load_trajectory_csv(c.trajectory_file, c, rows, error)) return false;
  for (const auto& r : rows) out.push_back(Eigen::Map<const ctr::JointVector>(r.data()));
  return true;
}

/// One line per measured point: what each model predicted before the move, and the measurement.
bool write_results(const std::string& path, const ex::TrajectoryApp& app) {
  std::ofstream f(path);
  if (!f) return false;
  f << "pass,index,measured_x_mm,measured_y_mm,measured_z_mm";
  for (const char* m : ex::kModelNames) f << ',' << m << "_x_mm," << m << "_y_mm," << m << "_z_mm";
  for (const char* m : ex::kModelNames) f << ",error_" << m << "_mm";
  f << ",experts_learned,experts_hybrid,tracker_frame,tracker_timestamp_ns\n";
  char buf[64];
  for (int p = 0; p < app.points_total(); ++p) {
    if (app.frames()[static_cast<std::size_t>(p)] == 0) break;  // not measured: the run ended
    const ex::StepRecord& r = app.records()[static_cast<std::size_t>(p)];
    f << r.pass << ',' << r.index;
    for (double v : r.measured_mm) {
      std::snprintf(buf, sizeof buf, ",%.6f", v);
      f << buf;
    }
    for (const auto& model : r.predicted_mm)
      for (double v : model) {
        std::snprintf(buf, sizeof buf, ",%.6f", v);
        f << buf;
      }
    for (const auto& model : r.predicted_mm) {
      double e = 0;
      for (int k = 0; k < 3; ++k) e += std::pow(model[k] - r.measured_mm[k], 2);
      std::snprintf(buf, sizeof buf, ",%.6f", std::sqrt(e));
      f << buf;
    }
    f << ',' << r.experts_learned << ',' << r.experts_hybrid << ','
      << app.frames()[static_cast<std::size_t>(p)] << ','
      << app.frame_timestamps()[static_cast<std::size_t>(p)] << '\n';
  }
  return static_cast<bool>(f);
}

void print_summary(const ex::TrajectoryApp& app) {
  double sum[ex::kModels] = {};
  int n = 0;
  for (int p = 0; p < app.points_total(); ++p) {
    if (app.frames()[static_cast<std::size_t>(p)] == 0) break;
    const ex::StepRecord& r = app.records()[static_cast<std::size_t>(p)];
    for (int m = 0; m < ex::kModels; ++m) {
      double e = 0;
      for (int k = 0; k < 3; ++k) e += std::pow(r.predicted_mm[m][k] - r.measured_mm[k], 2);
      sum[m] += std::sqrt(e);
    }
    ++n;
  }
  std::printf("points measured %d of %d\n", n, app.points_total());
  for (int m = 0; m < ex::kModels; ++m)
    std::printf("mean error %s %.4f mm\n", ex::kModelNames[m], n > 0 ? sum[m] / n : 0.0);
}

void print_hal_state(const co::Cia402Master& master, const hal::ndi::NdiTrackerClient& tracker,
                     const hal::SocketCanBus& bus) {
  const co::MasterFault& f = master.fault();
  std::printf("master state %s", co::to_string(master.state()));
  if (f.cause != co::FaultCause::None)
    std::printf(" fault %s joint %zu emcy 0x%04X", co::to_string(f.cause), f.joint, f.emcy_code);
  std::printf("\ntracker state %s", hal::ndi::to_string(tracker.state()));
  if (tracker.state() == hal::ndi::TrackerState::Error)
    std::printf(" error %s", hal::ndi::to_string(tracker.error()));
  const hal::CanBusStatus& s = bus.status();
  std::printf("\ncan bus %s tx_errors %u rx_errors %u\n", hal::to_string(s.state),
              static_cast<unsigned>(s.tx_error_count), static_cast<unsigned>(s.rx_error_count));
}

/// The tracker supervisor (tracker_loss = hold): while the loop holds for a lost tracker, takes
/// the client and its port from the RT thread every tracker_reopen_ms, re-opens the device (it
/// may be a new USB device or a new pty behind the same path), starts the client again and
/// hands it back; the loop carries on with the first fresh frame (runtime.md, tracker-hold).
void supervise_tracker(const robot::RobotConfig& cfg, const std::atomic<bool>& running,
                       const rt::RuntimeStatus& status, rt::HalRobotIo& io,
                       hal::TermiosSerialPort& port, hal::ndi::NdiTrackerClient& tracker,
                       const hal::LinuxClock& clock, hal::ndi::TrackerConfig tc) {
  const auto nap = [] {
    timespec ts{0, 100000000};
    nanosleep(&ts, nullptr);
  };
  const std::uint64_t interval = 1000000ULL * cfg.tracker_reopen_ms;
  std::uint64_t hold_since = 0;
  while (running.load()) {
    nap();
    if (status.machine.state() != rt::RunState::TrackerHold) {
      hold_since = 0;
      continue;
    }
    const std::uint64_t now = clock.now_ns();
    if (hold_since == 0) hold_since = now;
    if (now - hold_since < interval) continue;
    io.request_tracker_release();
    while (running.load() && !io.tracker_released()) nap();
    if (!running.load()) break;
    port.close();
    const bool opened =
        port.init(cfg.tracker_device.c_str(), cfg.tracker_baud) == hal::IoStatus::Ok;
    if (opened) {
      tracker.init(port, clock, tc);
      tracker.start();
    }
    io.reattach_tracker();  // closed: the client just sees no data; the next attempt re-opens
    std::fprintf(stderr, "ogpoe-robot: tracker lost: %s %s\n",
                 opened ? "re-opened" : "cannot re-open", cfg.tracker_device.c_str());
    hold_since = clock.now_ns();
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse_args(argc, argv, args)) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  robot::RobotConfig cfg = robot::default_robot_config();
  std::vector<rt::ConfigError> errors;
  robot::load_robot_config(args.config, cfg, errors);
  std::vector<ctr::JointVector> points;
  std::string error;
  if (errors.empty() && !trajectory_points(cfg, points, error)) {
    rt::ConfigError e;
    e.message = error;
    errors.push_back(e);
  }
  if (!errors.empty()) {
    for (const rt::ConfigError& e : errors)
      std::fprintf(stderr, "%s: %s\n", args.config.c_str(), e.message.c_str());
    return 2;
  }
  if (args.check) {
    std::printf("%s: ok (%d joints on %s, tracker %s, %zu trajectory points x %d passes)\n",
                args.config.c_str(), cfg.runtime.joints, cfg.can_interface.c_str(),
                cfg.tracker_device.c_str(), points.size(), cfg.passes);
    return 0;
  }

  // The HAL: CAN socket + CiA 402 master, serial port + NDI client.
  hal::LinuxClock clock;
  hal::SocketCanBus bus;
  hal::SocketCanConfig can_cfg{};
  can_cfg.interface = cfg.can_interface.c_str();
  if (bus.init(can_cfg) != hal::IoStatus::Ok) {
    std::fprintf(stderr, "ogpoe-robot: cannot open CAN interface %s: %s\n",
                 cfg.can_interface.c_str(), std::strerror(bus.errno_value()));
    return 1;
  }
  co::JointScale scales[robot::kRobotJoints];
  cfg.joint_scales(scales);
  co::MasterConfig mc;
  mc.joints = scales;
  mc.joint_count = robot::kRobotJoints;
  mc.sync_period_us = cfg.runtime.period_us;
  mc.heartbeat_timeout_ms = cfg.heartbeat_timeout_ms;
  mc.pdo_timeout_ms = cfg.pdo_timeout_ms;
  mc.sdo_timeout_ms = cfg.sdo_timeout_ms;
  co::Cia402Master master;
  if (!master.init(bus, clock, mc)) {
    std::fprintf(stderr, "ogpoe-robot: the CiA 402 master refused the drive table\n");
    return 1;
  }
  hal::TermiosSerialPort port;
  if (port.init(cfg.tracker_device.c_str(), cfg.tracker_baud) != hal::IoStatus::Ok) {
    std::fprintf(stderr, "ogpoe-robot: cannot open tracker device %s: %s\n",
                 cfg.tracker_device.c_str(), std::strerror(port.errno_value()));
    return 1;
  }
  hal::ndi::TrackerConfig tc{};
  tc.reply_timeout_ms = cfg.tracker_reply_timeout_ms;
  hal::ndi::NdiTrackerClient tracker;
  tracker.init(port, clock, tc);
  rt::HalRobotIo hal_io(master, tracker, static_cast<std::size_t>(cfg.tracker_tool));
  const std::uint64_t period_ns = 1000ULL * cfg.runtime.period_us;

  // The learner and the task.
  const ctr::RobotDesign design = ctr::rucker2010_design();
  const ctr::JointVector home = Eigen::Map<const ctr::JointVector>(cfg.runtime.home);
  const ex::ExperimentOptions options = learner_options(cfg);
  static ex::CosseratMean rt_mean;  // the RT loop's own Cosserat solver context
  const std::size_t total = points.size() * static_cast<std::size_t>(cfg.passes);
  auto learner = std::make_unique<ex::CtrLearner>(options, home, design, &rt_mean, total + 16);
  learner->set_serve_learned(cfg.predict_model == robot::PredictModel::Learned);
  ex::AppConfig ac;
  ac.points = &points;
  ac.passes = cfg.passes;
  ac.init_samples = cfg.runtime.n_init;
  ac.period_ns = static_cast<std::int64_t>(period_ns);
  ac.settle_ns = static_cast<std::int64_t>(cfg.settle_ms * 1e6);
  ac.predict_every_tick = cfg.predict_every_tick;
  for (int j = 0; j < robot::kRobotJoints; ++j)
    ac.speed[j] = cfg.speed_fraction * cfg.runtime.max_rate[j];
  for (int k = 0; k < 3; ++k) ac.base_in_tracker_m[k] = 1e-3 * cfg.tracker_base_mm[k];
  auto app = std::make_unique<ex::TrajectoryApp>(ac, nullptr, design, rt_mean, home);

  hal_io.set_tracker_recovery(cfg.runtime.tracker_loss_hold);
  rt::HoldKeepaliveIo io(hal_io);
  rt::Runtime<ex::CtrLearner> runtime(cfg.runtime, *learner, io, *app);
  if (!runtime.init(error)) {
    std::fprintf(stderr, "ogpoe-robot: %s\n", error.c_str());
    return 1;
  }
  std::fprintf(stderr, "ogpoe-robot: bringing up %d drives on %s and the tracker on %s\n",
               robot::kRobotJoints, cfg.can_interface.c_str(), cfg.tracker_device.c_str());
  if (!hal_io.bring_up(clock, period_ns, 1000000ULL * cfg.bring_up_timeout_ms)) {
    std::fprintf(stderr, "ogpoe-robot: bring-up failed\n");
    print_hal_state(master, tracker, bus);
    return 1;
  }
  rt::JointCommand hold{};
  for (int j = 0; j < robot::kRobotJoints; ++j)
    hold.position[j] = master.joint(static_cast<std::size_t>(j)).actual_unit;
  io.start(hold, static_cast<std::int64_t>(period_ns));
  std::fprintf(stderr, "ogpoe-robot: running%s; stop with SIGTERM%s%s\n",
               runtime.resumed_sequence() != 0 ? " (resumed from a checkpoint)" : "",
               cfg.runtime.operator_socket.empty() ? "" : " or: ogpoe_opview --socket ",
               cfg.runtime.operator_socket.c_str());
  std::atomic<bool> running{true};
  std::thread supervisor;
  if (cfg.runtime.tracker_loss_hold)
    supervisor = std::thread(supervise_tracker, std::cref(cfg), std::ref(running),
                             std::cref(runtime.status()), std::ref(hal_io), std::ref(port),
                             std::ref(tracker), std::cref(clock), tc);
  const int rc = runtime.run_realtime(args.ticks, true);
  running.store(false);
  if (supervisor.joinable()) supervisor.join();
  io.stop();

  // Orderly end on the bus: drives shut down and NMT stopped, the tracker stopped.
  master.stop();
  tracker.stop();
  for (int i = 0; i < 200; ++i) {
    master.cycle();
    tracker.poll();
    clock.sleep_until_ns(clock.now_ns() + period_ns);
  }
  const rt::RuntimeStatus& st = runtime.status();
  std::fputs(rt::format_status(st).c_str(), stdout);
  print_hal_state(master, tracker, bus);
  print_summary(*app);
  if (!cfg.results_path.empty() && !write_results(cfg.results_path, *app))
    std::fprintf(stderr, "ogpoe-robot: cannot write %s\n", cfg.results_path.c_str());
  std::fflush(stdout);
  if (rc != 0) return 1;
  return rt::is_fault(st.machine.stop_reason()) ? 1 : 0;
}
