#include "ctr_runtime.hpp"

#include <time.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "ctr_learner.hpp"
#include "ogpoe/ctr/trajectory.hpp"
#include "ogpoe/ctr/true_robot.hpp"
#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/hal/linux_clock.hpp"
#include "ogpoe/hal/ndi/tracker_client.hpp"
#include "ogpoe/hal/null.hpp"
#include "ogpoe/hal/sim_can.hpp"
#include "ogpoe/hal/sim_serial.hpp"
#include "ogpoe/runtime/hal_io.hpp"
#include "ogpoe/runtime/hold_keepalive.hpp"
#include "ogpoe/runtime/runtime.hpp"
#include "ogpoe/runtime/timing.hpp"
#include "ogpoe/sim/cia402_drive.hpp"
#include "ogpoe/sim/ndi_tracker.hpp"
#include "trajectory_app.hpp"

namespace ogpoe::ctr::experiments {
namespace {

namespace rt = ogpoe::runtime;
namespace co = ogpoe::hal::canopen;
using Snapshot = CtrLearner::Snapshot;

constexpr std::int64_t kPeriodNs = 1000000;  // the 1 kHz loop = the master's SYNC period
constexpr std::uint64_t kStartNs = 1000000000ULL;

std::int64_t clock_ns(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// What the simulation knows about one tracker measurement (never seen by the models).
struct Truth {
  double tip_m[3] = {};
  double force_n = 0.0;
  bool in_contact = false;
  bool valid = false;
};

// The tracked sensor: the TrueRobot's tip at the simulated drives' positions (as
// sim::CtrTipSource), plus the true tip and contact state of every measurement by tracker frame
// number, for the errors against the truth. The obstacle is switched on request of the RT
// side (an atomic) and applied here, on the simulation side, before the next measurement.
class RecordingTip final : public sim::TipSource, public ObstacleSwitch {
 public:
  RecordingTip(sim::SimDriveChain& drives, TrueRobot& robot, std::size_t max_frames)
      : drives_(drives),
        robot_(robot),
        delayed_robot_(rucker2010_design(), default_true_robot_params()),
        truth_(max_frames) {}

  /// The tracker's latency: a frame generated at t reports the tip at the joints of t - latency
  /// (the rig's measurement-to-timestamp delay; the runtime's tracker_latency_us compensates).
  void set_latency_ns(std::int64_t ns) noexcept { latency_ns_ = ns; }
  /// Simulation side, every poll: the drives' joints now (the history the latency reads).
  void record(std::uint64_t now_ns) noexcept {
    JointVector q;
    if (!joints_now(q)) return;
    history_[head_ % kHistory] = Pose{now_ns, q};
    ++head_;
  }

  bool tip_position_m(std::uint64_t t_ns, double position_m[3]) noexcept override {
    const int request = obstacle_request_.exchange(-1, std::memory_order_acq_rel);
    if (request == 1) {
      robot_.set_obstacle(obstacle_);
      delayed_robot_.set_obstacle(obstacle_);
    }
    if (request == 0) {
      robot_.clear_obstacle();
      delayed_robot_.clear_obstacle();
    }
    ++frame_;  // SimNdiTracker::measure numbers its frames 1, 2, ... and asks once per frame
    JointVector q;
    if (!joints_now(q)) return false;
    TipState tip;
    if (robot_.move_to(q, tip) != Status::Ok) {
      ++failed_;
      return false;
    }
    // The truth is the robot's tip now; the frame reports the tip of latency ago (a second
    // solve on a robot of its own, so the true robot's state is not disturbed).
    TipState reported = tip;
    if (latency_ns_ > 0) {
      JointVector q_then = q;
      delayed_joints(static_cast<std::int64_t>(t_ns) - latency_ns_, q_then);
      if (delayed_robot_.move_to(q_then, reported) != Status::Ok) {
        ++failed_;
        return false;
      }
    }
    for (int i = 0; i < 3; ++i) position_m[i] = reported.position_m(i);
    if (frame_ < truth_.size()) {
      Truth& t = truth_[frame_];
      for (int i = 0; i < 3; ++i) t.tip_m[i] = tip.position_m(i);
      t.in_contact = tip.in_contact;
      t.force_n = tip.tip_force_n.norm();
      t.valid = true;
    }
    return true;
  }

  void set_obstacle_plane(const ContactPlane& p) noexcept { obstacle_ = p; }
  void request_obstacle(bool on) noexcept override {
    obstacle_request_.store(on ? 1 : 0, std::memory_order_release);
  }
  const Truth* truth(std::uint32_t frame) const noexcept {
    return frame < truth_.size() && truth_[frame].valid ? &truth_[frame] : nullptr;
  }
  long failed() const noexcept { return failed_; }

 private:
  struct Pose {
    std::uint64_t t_ns = 0;
    JointVector q = JointVector::Zero();
  };
  static constexpr std::size_t kHistory = 256;  // 256 ms at the 1 kHz simulation step

  bool joints_now(JointVector& q) const noexcept {
    for (std::size_t j = 0; j < co::kCtrJoints; ++j) {
      const sim::SimCia402Drive* d = drives_.by_node(co::kCtrJointTable[j].node_id);
      if (d == nullptr) return false;
      q(static_cast<Eigen::Index>(j)) = co::kCtrJointTable[j].to_unit(d->position_counts());
    }
    return true;
  }
  /// The newest recorded pose at or before t (the oldest kept if t is older still).
  void delayed_joints(std::int64_t t_ns, JointVector& q) const noexcept {
    const std::size_t n = head_ < kHistory ? head_ : kHistory;
    for (std::size_t k = 1; k <= n; ++k) {
      const Pose& p = history_[(head_ - k) % kHistory];
      q = p.q;
      if (static_cast<std::int64_t>(p.t_ns) <= t_ns) return;
    }
  }

  sim::SimDriveChain& drives_;
  TrueRobot& robot_;
  TrueRobot delayed_robot_;  ///< solves the reported (delayed) pose
  std::vector<Truth> truth_;
  Pose history_[kHistory];
  std::size_t head_ = 0;
  std::int64_t latency_ns_ = 0;
  std::size_t frame_ = 0;
  long failed_ = 0;
  ContactPlane obstacle_{};
  std::atomic<int> obstacle_request_{-1};
};

// The simulated rig: CAN network + six drives, serial line + tracker, the robot, the HAL
// clients. Lock-step: ManualClock driven by the loop's SimulatedClock. Real time: LinuxClock and
// a 1 kHz simulation thread for the devices (the network and the line are thread-safe).
struct World {
  World(bool realtime, const JointVector& start, std::size_t max_frames, std::uint64_t tracker_seed)
      : clock(realtime ? static_cast<hal::Clock&>(linux_clock) : manual),
        net(clock),
        link(clock, 115200),
        robot(rucker2010_design(), default_true_robot_params()),
        tip(drives, robot, max_frames) {
    master_port = net.attach();
    drive_port = net.attach();
    std::int32_t initial[co::kCtrJoints];
    for (std::size_t j = 0; j < co::kCtrJoints; ++j)
      initial[j] = co::kCtrJointTable[j].to_counts(start(static_cast<Eigen::Index>(j)));
    drives.add_ctr_drives(initial);
    drives.poll(*drive_port, clock.now_ns());
    if (tracker_seed != 0) tracker_params.seed = tracker_seed;
    tracker.init(link.b(), tip, tracker_params);
    client.init(link.a(), clock, hal::ndi::TrackerConfig{});
    master_ok = master.init(*master_port, clock, co::MasterConfig{});
    loop_clock.set_advance_hook(&World::advance, this);
  }
  ~World() { stop_thread(); }

  void poll(std::uint64_t now) noexcept {
    drives.poll(*drive_port, now);
    tip.record(now);
    tracker.poll(now);
  }
  // Lock-step: the devices run at the loop's new time.
  static void advance(void* self, std::int64_t t_ns) noexcept {
    auto* w = static_cast<World*>(self);
    w->manual.set_ns(static_cast<std::uint64_t>(t_ns));
    w->poll(w->manual.now_ns());
  }
  static void step_world(void* self) {
    auto* w = static_cast<World*>(self);
    w->loop_clock.sleep_until_ns(w->loop_clock.now_ns() + kPeriodNs);
  }
  void start_thread() {
    stop.store(false);
    thread = std::thread([this] {
      std::int64_t next = mono_ns();
      while (!stop.load(std::memory_order_acquire)) {
        poll(linux_clock.now_ns());
        next += kPeriodNs;
        const std::int64_t now = mono_ns();
        if (now - next > 20 * kPeriodNs) next = now;  // starved: do not catch up in a burst
        timespec ts{static_cast<time_t>(next / 1000000000LL),
                    static_cast<long>(next % 1000000000LL)};
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
        }
      }
    });
  }
  void stop_thread() {
    stop.store(true, std::memory_order_release);
    if (thread.joinable()) thread.join();
  }

  hal::ManualClock manual{kStartNs};
  hal::LinuxClock linux_clock;
  hal::Clock& clock;
  hal::SimCanNetwork net;
  hal::SimCanPort* master_port = nullptr;
  hal::SimCanPort* drive_port = nullptr;
  sim::SimDriveChain drives;
  hal::SimSerialLink link;
  sim::TrackerParams tracker_params{};
  TrueRobot robot;
  RecordingTip tip;
  sim::SimNdiTracker tracker;
  co::Cia402Master master;
  hal::ndi::NdiTrackerClient client;
  rt::SimulatedClock loop_clock{static_cast<std::int64_t>(kStartNs)};
  bool master_ok = false;
  std::atomic<bool> stop{false};
  std::thread thread;
};

// The RT loop's real work per cycle (read .. write): in lock-step the loop's clock is simulated,
// so this is what says whether each cycle fits the 1 ms period. Wall time (CLOCK_MONOTONIC)
// includes preemption by other processes on a shared machine; the thread's CPU time is the
// work itself.
class TimedIo final : public rt::RobotIo {
 public:
  explicit TimedIo(rt::RobotIo& io) noexcept : io_(io) {}

  rt::IoResult read(rt::JointState& joints, rt::TrackerSample& tracker) noexcept override {
    t0_ = mono_ns();
    c0_ = clock_ns(CLOCK_THREAD_CPUTIME_ID);
    return io_.read(joints, tracker);
  }
  rt::IoResult write(const rt::JointCommand& command) noexcept override {
    const rt::IoResult r = io_.write(command);
    const std::int64_t dt = mono_ns() - t0_;
    const std::int64_t dc = clock_ns(CLOCK_THREAD_CPUTIME_ID) - c0_;
    cycle.record(dt);
    cycle_cpu.record(dc);
    if (dt > kPeriodNs) ++over_budget;
    if (dc > kPeriodNs) ++over_budget_cpu;
    return r;
  }
  void describe_fault(char* out, std::size_t size) const noexcept override {
    io_.describe_fault(out, size);
  }
  Durations cycle, cycle_cpu;
  std::uint64_t over_budget = 0, over_budget_cpu = 0;

 private:
  rt::RobotIo& io_;
  std::int64_t t0_ = 0, c0_ = 0;
};

// The truth of each measured frame, after the run (the RT thread has ended).
void finish(const TrajectoryApp& app, const RecordingTip& tip, Result& r) {
  r.steps.clear();
  for (int p = 0; p < app.points_total(); ++p) {
    StepRecord s = app.records()[static_cast<std::size_t>(p)];
    const Truth* t = tip.truth(app.frames()[static_cast<std::size_t>(p)]);
    if (t == nullptr) break;  // the run ended before this point was measured
    for (int k = 0; k < 3; ++k) s.true_mm[k] = 1e3 * t->tip_m[k];
    s.in_contact = t->in_contact;
    s.tip_force_n = t->force_n;
    for (int mi = 0; mi < kModels; ++mi) {
      double em = 0, et = 0;
      for (int k = 0; k < 3; ++k) {
        em += std::pow(s.predicted_mm[mi][k] - s.measured_mm[k], 2);
        et += std::pow(s.predicted_mm[mi][k] - s.true_mm[k], 2);
      }
      s.error_measured_mm[mi] = std::sqrt(em);
      s.error_true_mm[mi] = std::sqrt(et);
    }
    r.steps.push_back(s);
  }
}

rt::RuntimeConfig runtime_config(const ExperimentOptions& o, const JointVector& start) {
  rt::RuntimeConfig c;
  c.period_us = static_cast<std::uint32_t>(kPeriodNs / 1000);
  c.realtime = rt::RealtimeMode::BestEffort;  // the run says what it got (RuntimeMetrics)
  c.n_init = kInitialSamples;
  // One sample per update: the application waits for each update before its next prediction,
  // so the worker never has more than one new sample (docs/results/ctr.md).
  c.n_new = 1;
  c.joints = 6;
  for (std::size_t j = 0; j < 6; ++j) {
    c.home[j] = start(static_cast<Eigen::Index>(j));
    c.min_position[j] = co::kCtrJointTable[j].min_unit;
    c.max_position[j] = co::kCtrJointTable[j].max_unit;
  }
  // Safety rate limits: 50 mm/s per carriage, 3 rad/s per rotation stage (the simulated drives
  // slew far faster); the application ramps at 80 % of them.
  for (std::size_t j = 0; j < 6; ++j) c.max_rate[j] = j < 3 ? 0.05 : 3.0;
  c.init_seed = o.seed;
  c.init_dwell_ms = static_cast<std::int64_t>(o.settle_ms);
  c.tracker_stale_ms = 100;  // 40 Hz tracker: a frame every 25 ms
  c.joint_stale_ms = 20;
  if (o.realtime) {
    // This shared 2-core host stalls even a SCHED_FIFO thread for up to ~100 ms at times
    // (docs/results/ctr.md); the limits leave room for one such stall (they are counted as
    // missed periods) instead of ending the run.
    c.tracker_stale_ms = 300;
    c.joint_stale_ms = 250;
  }
  c.checkpoint_period_s = 0;
  // The simulated tracker's latency is compensated only if asked (the study in ctr.md).
  if (o.align_tracker_latency)
    c.tracker_latency_us = static_cast<std::int64_t>(std::lround(o.tracker_latency_ms * 1e3));
  return c;
}

void fill_metrics(Result& res, const rt::Runtime<CtrLearner>& runtime, const CtrLearner& learner,
                  const TrajectoryApp& app, const TimedIo& io, const rt::HalRobotIo& hal_io,
                  bool realtime, double wall_s, const std::string& log) {
  RuntimeMetrics& m = res.runtime;
  const rt::RuntimeStatus& st = runtime.status();
  m.used = true;
  m.realtime = realtime;
  m.fifo = realtime && runtime.rt_report().fifo;
  m.memory_locked = realtime && log.find("mlockall") == std::string::npos;
  m.rt_setup = log;
  m.stop_reason = rt::to_string(st.machine.stop_reason());
  m.ticks = st.ticks.load();
  m.overruns = st.overruns.load();
  m.wall_s = wall_s;
  m.duration_s = realtime ? wall_s : 1e-9 * static_cast<double>(m.ticks) * kPeriodNs;
  m.cycles_over_budget = io.over_budget;
  m.cycles_over_budget_cpu = io.over_budget_cpu;
  m.cycle_us = io.cycle.quantiles_us();
  m.cycle_cpu_us = io.cycle_cpu.quantiles_us();
  if (realtime) {
    const rt::StageCounter& w = st.timing[rt::Stage::WakeLatency];
    m.wake_latency_us.count = static_cast<long>(w.count());
    m.wake_latency_us.mean = 1e-3 * w.mean_ns();
    m.wake_latency_us.median = static_cast<double>(w.histogram().quantile_us(0.5));
    m.wake_latency_us.p99 = static_cast<double>(w.histogram().quantile_us(0.99));
    m.wake_latency_us.max = 1e-3 * static_cast<double>(w.max_ns());
    // Wake-ups later than one period (each stall of the thread shows as one such wake-up; the
    // periods it spanned are the missed periods).
    for (std::size_t b = rt::DurationHistogram::bin_of(kPeriodNs); b < rt::DurationHistogram::kBins;
         ++b)
      m.late_wakeups += w.histogram().bin(b);
  }
  const CtrLearner::UpdateTimes& t = learner.update_times();
  m.learned_update_ms = quantiles(t.learned_wall);
  m.learned_update_cpu_ms = quantiles(t.learned_cpu);
  m.hybrid_update_ms = quantiles(t.hybrid_wall);
  m.hybrid_update_cpu_ms = quantiles(t.hybrid_cpu);
  m.updates_per_s =
      m.duration_s > 0 ? static_cast<double>(t.learned_wall.size()) / m.duration_s : 0;
  m.predict_learned_us = app.predict_learned.quantiles_us();
  m.predict_hybrid_us = app.predict_hybrid.quantiles_us();
  m.predict_analytical_us = app.predict_analytical.quantiles_us();
  m.predictions = app.predictions;
  m.learning_ticks = app.learning_ticks;
  // Over the learning state (the initialisation has no model to predict with).
  m.prediction_rate_hz = app.learning_ticks > 0
                             ? 1e9 / kPeriodNs * static_cast<double>(app.predictions) /
                                   static_cast<double>(app.learning_ticks)
                             : 0;
  m.model_wait_ms = quantiles(app.model_wait_ms());
  m.stale_points = app.stale_points;
  m.init_samples = st.init_samples.load();
  m.batches = st.batches.load();
  m.train_failures = st.train_failures.load();
  m.samples_dropped = st.samples_dropped.load();
  m.io_errors = st.io_errors.load();
  m.rejected_targets = hal_io.rejected_targets();
  res.failed_updates = static_cast<int>(learner.learned_failures() + learner.hybrid_failures());

  Timing& tm = res.timing;  // the direct driver's summary fields, for the common printout
  tm.update_mean_ms = m.learned_update_ms.mean;
  tm.update_max_ms = m.learned_update_ms.max;
  tm.update_cpu_mean_ms = m.learned_update_cpu_ms.mean;
  tm.update_cpu_max_ms = m.learned_update_cpu_ms.max;
  tm.hybrid_update_mean_ms = m.hybrid_update_ms.mean;
  tm.predict_mean_us = m.predict_learned_us.mean;
  tm.predict_max_us = m.predict_learned_us.max;
  tm.hybrid_predict_mean_us = m.predict_hybrid_us.mean;
  tm.analytical_predict_mean_us = m.predict_analytical_us.mean;
}

Result run_runtime(const ExperimentOptions& o, const std::vector<JointVector>& points,
                   const JointVector& start, const JointVector& offset,
                   const ContactPlane* obstacle) {
  Result res;
  const RobotDesign design = rucker2010_design();
  const std::size_t total = points.size() * static_cast<std::size_t>(o.passes);
  // Bounds, far above what a run needs (~0.1 s per point, ~0.1 s per initial sample).
  const std::uint64_t max_ticks = 120000 + 1000 * static_cast<std::uint64_t>(total);
  const std::size_t max_frames = static_cast<std::size_t>(max_ticks / 25 + 1000);
  auto world = std::make_unique<World>(o.realtime, start, max_frames, o.tracker_seed);
  if (obstacle != nullptr) world->tip.set_obstacle_plane(*obstacle);
  world->tip.set_latency_ns(static_cast<std::int64_t>(std::lround(o.tracker_latency_ms * 1e6)));
  res.runtime.used = true;
  if (!world->master_ok) {
    res.runtime.stop_reason = "CiA 402 master init failed";
    return res;
  }
  rt::HalRobotIo hal_io(world->master, world->client);
  if (o.realtime) world->start_thread();
  const bool up = o.realtime ? hal_io.bring_up(world->linux_clock, kPeriodNs, 10000000000ULL)
                             : hal_io.bring_up(world->manual, kPeriodNs, 10000000000ULL,
                                               &World::step_world, world.get());
  if (!up) {
    res.runtime.stop_reason = "HAL bring-up failed (drives or tracker)";
    return res;
  }
  // Real time: the bus is held between the bring-up and the RT loop's first cycle
  // (hold_keepalive.hpp); TimedIo times the loop's own cycles.
  rt::HoldKeepaliveIo keepalive(hal_io);
  TimedIo io(keepalive);
  if (o.realtime) {
    rt::JointCommand hold{};
    for (std::size_t j = 0; j < co::kCtrJoints; ++j)
      hold.position[j] = world->master.joint(j).actual_unit;
    keepalive.start(hold, kPeriodNs);
  }
  // The RT thread's hybrid mean (the app gives it the RT thread's solvers; the worker has its own).
  CosseratMean rt_mean;
  auto learner = std::make_unique<CtrLearner>(o, offset, design, &rt_mean, total + 16);
  AppConfig ac;
  ac.points = &points;
  ac.passes = o.passes;
  ac.obstacle_first_pass = obstacle != nullptr;
  const rt::RuntimeConfig cfg = runtime_config(o, start);
  for (int j = 0; j < 6; ++j) ac.speed[j] = 0.8 * cfg.max_rate[j];  // within the safety limit
  ac.settle_ns = static_cast<std::int64_t>(o.settle_ms * 1e6);
  ac.predict_every_tick = o.predict_every_tick;
  for (int k = 0; k < 3; ++k) ac.base_in_tracker_m[k] = world->tracker_params.base_in_tracker_m[k];
  auto app = std::make_unique<TrajectoryApp>(ac, &world->tip, design, rt_mean, start);
  std::string log;
  rt::Runtime<CtrLearner> runtime(cfg, *learner, io, *app,
                                  [&log](const std::string& msg) { log += msg + "\n"; });
  std::string error;
  if (!runtime.init(error)) {
    res.runtime.stop_reason = "runtime init failed: " + error;
    return res;
  }
  const std::int64_t w0 = mono_ns();
  if (o.realtime) {
    runtime.run_realtime(max_ticks, true);
  } else {
    runtime.run_lockstep(world->loop_clock, max_ticks);
  }
  const double wall_s = 1e-9 * static_cast<double>(mono_ns() - w0);
  if (o.realtime) world->stop_thread();
  finish(*app, world->tip, res);
  if (std::getenv("OGPOE_CTR_DIAG") != nullptr) {  // the experts' hyperparameters at the end
    for (const Model* mdl : {&learner->learned(), &learner->hybrid()})
      for (int k = 0; k < mdl->experts(); ++k) {
        const auto& h = mdl->expert(k).hyper;
        std::printf("  %s expert %d: sf2 %.3g sn2 %.3g n %ld ell",
                    mdl == &learner->learned() ? "learned" : "hybrid", k,
                    std::exp(h.kernel.log_sf2), std::exp(h.log_sn2), mdl->expert(k).samples_seen);
        for (int d = 0; d < 6; ++d) std::printf(" %.3g", std::exp(h.kernel.log_ell(d)));
        std::printf("\n");
      }
  }
  fill_metrics(res, runtime, *learner, *app, io, hal_io, o.realtime, wall_s, log);
  res.failed_solves = static_cast<int>(world->tip.failed() + rt_mean.failures +
                                       app->analytical_failures + learner->mean_solve_failures());
  return res;
}

}  // namespace

Result run_free_space_runtime(const ExperimentOptions& o) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  std::vector<JointVector> traj(static_cast<std::size_t>(o.workspace_points));
  workspace_trajectory(d, lim, traj.data(), o.workspace_points);
  if (o.points_limit > 0 && o.points_limit < o.workspace_points)
    traj.resize(static_cast<std::size_t>(o.points_limit));
  return run_runtime(o, traj, rucker2010_home(), rucker2010_home(), nullptr);
}

Result run_dynamic_load_runtime(const ExperimentOptions& o) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  const JointVector center = triangle_center_joints(d);
  // Planning (IK) on a robot of its own, so the rig's robot starts without history.
  TrueRobot planner(d, default_true_robot_params());
  Triangle tri = default_triangle(planner, center);
  tri.points_per_edge = o.triangle_points_per_edge;
  std::vector<JointVector> tq(static_cast<std::size_t>(tri.count()));
  if (triangle_trajectory(planner, lim, tri, center, tq.data()) != Status::Ok) {
    Result failed;
    failed.failed_solves = 1;
    return failed;
  }
  const ContactPlane wall = triangle_obstacle(tri);
  return run_runtime(o, tq, tq[0], center, &wall);
}

}  // namespace ogpoe::ctr::experiments
