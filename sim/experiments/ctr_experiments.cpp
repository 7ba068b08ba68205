#include "ctr_experiments.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>

#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ctr/em_sensor.hpp"
#include "ogpoe/ctr/trajectory.hpp"
#include "ogpoe/ctr/true_robot.hpp"
#include "ogpoe/ogpoe_model.hpp"

namespace ogpoe::ctr::experiments {
namespace {

// The model shape of the brief: D = 6 joints, M = 25 inducing points, R = 3 shared outputs,
// K = 64 experts, batches of up to 100 samples (the 50 initial samples go in one batch).
using Model = OgpoeModel<6, 25, 3, 64, 100>;
using Clock = std::chrono::steady_clock;

// Thread CPU time: the machine is shared, so wall time includes waiting for a core.
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

double elapsed_us(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

// Hybrid mode: m(q) = Cosserat tip in mm. The solver keeps a warm start, hence the mutable
// context behind the const pointer the MeanFunction interface passes.
struct CosseratMean {
  CosseratModel* model;
  int* failures;
};
// Learned mode: a constant prior mean, the average of the initial measurements (no physics; it
// only keeps a new expert far from its data from predicting a tip at the origin).
void constant_mean(const double*, double* out, const void* context) {
  const auto* c = static_cast<const Vec3*>(context);
  for (int r = 0; r < 3; ++r) out[r] = (*c)(r);
}
void cosserat_mean(const double* x, double* out, const void* context) {
  const auto* c = static_cast<const CosseratMean*>(context);
  TipState tip;
  const JointVector q = Eigen::Map<const JointVector>(x);
  if (c->model->solve(q, tip) != Status::Ok) ++*c->failures;
  for (int r = 0; r < 3; ++r) out[r] = 1e3 * tip.position_m(r);
}

Model::Config model_config(const ExperimentOptions& o, const JointVector& offset) {
  Model::Config c;
  c.lambda = o.lambda;
  c.input_offset = offset;
  for (int j = 0; j < 3; ++j) {
    c.input_scale(j) = o.beta_scale_m;
    c.input_scale(j + 3) = o.alpha_scale_rad;
  }
  return c;
}

// Shared driver: the models, the robot and the tracker, one step at a time.
class Bench {
 public:
  Bench(const ExperimentOptions& o, const JointVector& offset)
      : design_(rucker2010_design()),
        robot_(design_, default_true_robot_params()),
        analytical_(design_),
        hybrid_solver_(design_),
        learned_(std::make_unique<Model>()),
        hybrid_(std::make_unique<Model>()) {
    mean_ctx_ = CosseratMean{&hybrid_solver_, &result_.failed_solves};
    learned_config_ = model_config(o, offset);
    Model::Config hc = model_config(o, offset);
    hc.mean_function.fn = &cosserat_mean;
    hc.mean_function.context = &mean_ctx_;
    hybrid_->configure(hc);
  }

  TrueRobot& robot() { return robot_; }

  // Moves the robot and returns the EM measurement (mm); the sensor clock advances one frame.
  Vec3 move_and_measure(const JointVector& q, TipState& truth) {
    if (robot_.move_to(q, truth) != Status::Ok) ++result_.failed_solves;
    const EmMeasurement m = sensor_.measure(t_us_, truth.position_m);
    t_us_ += sensor_.period_us();
    return 1e3 * m.position_m;
  }

  void initialise(const JointVector* q, int n) {
    std::vector<double> X(static_cast<std::size_t>(6 * n)), Y(static_cast<std::size_t>(3 * n));
    for (int i = 0; i < n; ++i) {
      TipState truth;
      const Vec3 y = move_and_measure(q[i], truth);
      for (int j = 0; j < 6; ++j) X[static_cast<std::size_t>(6 * i + j)] = q[i](j);
      for (int r = 0; r < 3; ++r) Y[static_cast<std::size_t>(3 * i + r)] = y(r);
    }
    prior_mean_mm_ = Eigen::Map<const Eigen::Matrix3Xd>(Y.data(), 3, n).rowwise().mean();
    learned_config_.mean_function.fn = &constant_mean;
    learned_config_.mean_function.context = &prior_mean_mm_;
    learned_->configure(learned_config_);
    if (learned_->add_batch(X.data(), Y.data(), n) != Status::Ok) ++result_.failed_updates;
    if (hybrid_->add_batch(X.data(), Y.data(), n) != Status::Ok) ++result_.failed_updates;
  }

  // Predict with the three models for q, move, measure, train; records the step.
  void step(const JointVector& q, int pass, int index) {
    StepRecord s;
    s.pass = pass;
    s.index = index;
    Vec3 pred[kModels];
    TipState tip;
    auto t0 = Clock::now();
    if (analytical_.solve(q, tip) != Status::Ok) ++result_.failed_solves;
    t_analytical_us_ += elapsed_us(t0);
    pred[0] = 1e3 * tip.position_m;
    t0 = Clock::now();
    pred[1] = learned_->predict(q.data()).mean;
    const double tp = elapsed_us(t0);
    t_predict_us_ += tp;
    max_predict_us_ = std::max(max_predict_us_, tp);
    t0 = Clock::now();
    pred[2] = hybrid_->predict(q.data()).mean;
    t_hybrid_predict_us_ += elapsed_us(t0);

    TipState truth;
    const Vec3 y = move_and_measure(q, truth);
    const Vec3 y_true = 1e3 * truth.position_m;

    t0 = Clock::now();
    const double c0 = thread_cpu_us();
    if (learned_->add_batch(q.data(), y.data(), 1) != Status::Ok) ++result_.failed_updates;
    const double tc = thread_cpu_us() - c0;
    const double tu = elapsed_us(t0);
    t_update_cpu_us_ += tc;
    max_update_cpu_us_ = std::max(max_update_cpu_us_, tc);
    t_update_us_ += tu;
    max_update_us_ = std::max(max_update_us_, tu);
    t0 = Clock::now();
    if (hybrid_->add_batch(q.data(), y.data(), 1) != Status::Ok) ++result_.failed_updates;
    t_hybrid_update_us_ += elapsed_us(t0);

    for (int r = 0; r < 3; ++r) {
      s.measured_mm[r] = y(r);
      s.true_mm[r] = y_true(r);
      for (int m = 0; m < kModels; ++m) s.predicted_mm[m][r] = pred[m](r);
    }
    for (int m = 0; m < kModels; ++m) {
      s.error_measured_mm[m] = (pred[m] - y).norm();
      s.error_true_mm[m] = (pred[m] - y_true).norm();
    }
    s.experts_learned = learned_->experts();
    s.experts_hybrid = hybrid_->experts();
    s.in_contact = truth.in_contact;
    s.tip_force_n = truth.tip_force_n.norm();
    result_.steps.push_back(s);
  }

  Result finish() {
    const double n = std::max<double>(1.0, static_cast<double>(result_.steps.size()));
    Timing& t = result_.timing;
    t.update_mean_ms = 1e-3 * t_update_us_ / n;
    t.update_max_ms = 1e-3 * max_update_us_;
    t.update_cpu_mean_ms = 1e-3 * t_update_cpu_us_ / n;
    t.update_cpu_max_ms = 1e-3 * max_update_cpu_us_;
    t.hybrid_update_mean_ms = 1e-3 * t_hybrid_update_us_ / n;
    t.predict_mean_us = t_predict_us_ / n;
    t.predict_max_us = max_predict_us_;
    t.hybrid_predict_mean_us = t_hybrid_predict_us_ / n;
    t.analytical_predict_mean_us = t_analytical_us_ / n;
    return std::move(result_);
  }

 private:
  RobotDesign design_;
  TrueRobot robot_;
  CosseratModel analytical_;
  CosseratModel hybrid_solver_;  ///< own warm start for the hybrid mean
  EmSensor sensor_;
  std::unique_ptr<Model> learned_, hybrid_;
  CosseratMean mean_ctx_{};
  Model::Config learned_config_;
  Vec3 prior_mean_mm_ = Vec3::Zero();
  Result result_;
  std::uint64_t t_us_ = 0;
  double t_update_cpu_us_ = 0, max_update_cpu_us_ = 0;
  double t_update_us_ = 0, max_update_us_ = 0, t_hybrid_update_us_ = 0;
  double t_predict_us_ = 0, max_predict_us_ = 0, t_hybrid_predict_us_ = 0, t_analytical_us_ = 0;
};

}  // namespace

ErrorStats error_stats(const std::vector<double>& v) {
  ErrorStats s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) {
    s.std += (x - s.mean) * (x - s.mean);
    s.max = std::max(s.max, x);
  }
  s.std = std::sqrt(s.std / static_cast<double>(v.size()));
  return s;
}

ErrorStats pass_stats(const Result& r, int model, int pass, bool against_true) {
  std::vector<double> v;
  for (const StepRecord& s : r.steps)
    if (pass < 0 || s.pass == pass)
      v.push_back(against_true ? s.error_true_mm[model] : s.error_measured_mm[model]);
  return error_stats(v);
}

int recovery_steps(const Result& r, int model, int from, double threshold_mm, int hold, int until) {
  if (from < 0) return -1;
  const int n = static_cast<int>(r.steps.size());
  bool exceeded = false;
  int run = 0;
  for (int k = from; k < n; ++k) {
    const bool below = r.steps[static_cast<std::size_t>(k)].error_true_mm[model] < threshold_mm;
    if (!below && (until < 0 || k < until)) exceeded = true;
    if (!exceeded) {
      if (until >= 0 && k >= until) return 0;
      continue;
    }
    run = below ? run + 1 : 0;
    if (run >= hold) return k - hold + 1 - from;
  }
  return exceeded ? -1 : 0;
}

Result run_free_space(const ExperimentOptions& o) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  const JointVector home = rucker2010_home();
  Bench bench(o, home);
  JointVector init[kInitialSamples];
  near_home_samples(home, o.seed, init, kInitialSamples);
  bench.initialise(init, kInitialSamples);
  std::vector<JointVector> traj(static_cast<std::size_t>(o.workspace_points));
  workspace_trajectory(d, lim, traj.data(), o.workspace_points);
  for (int pass = 0; pass < o.passes; ++pass)
    for (int k = 0; k < o.workspace_points; ++k)
      bench.step(traj[static_cast<std::size_t>(k)], pass, k);
  return bench.finish();
}

Result run_dynamic_load(const ExperimentOptions& o) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  const JointVector center = triangle_center_joints(d);
  Bench bench(o, center);
  TrueRobot& robot = bench.robot();
  Triangle tri = default_triangle(robot, center);
  tri.points_per_edge = o.triangle_points_per_edge;
  std::vector<JointVector> tq(static_cast<std::size_t>(tri.count()));
  Result failed;
  if (triangle_trajectory(robot, lim, tri, center, tq.data()) != Status::Ok) {
    failed.failed_solves = 1;
    return failed;
  }
  // The initial samples around the path's start, like the free-space experiment around home.
  JointVector init[kInitialSamples];
  near_home_samples(tq[0], o.seed, init, kInitialSamples);
  robot.reset();
  bench.initialise(init, kInitialSamples);
  const ContactPlane wall = triangle_obstacle(tri);
  for (int pass = 0; pass < o.passes; ++pass) {
    if (pass == 0)
      robot.set_obstacle(wall);
    else
      robot.clear_obstacle();
    for (int k = 0; k < tri.count(); ++k) bench.step(tq[static_cast<std::size_t>(k)], pass, k);
  }
  return bench.finish();
}

bool write_csv(const Result& r, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f,
               "step,pass,index,meas_x,meas_y,meas_z,true_x,true_y,true_z,ana_x,ana_y,ana_z,"
               "gp_x,gp_y,gp_z,hyb_x,hyb_y,hyb_z,err_ana,err_gp,err_hyb,errt_ana,errt_gp,"
               "errt_hyb,k_learned,k_hybrid,contact,force_n\n");
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const StepRecord& s = r.steps[i];
    std::fprintf(f, "%zu,%d,%d", i, s.pass, s.index);
    for (double v : s.measured_mm) std::fprintf(f, ",%.4f", v);
    for (double v : s.true_mm) std::fprintf(f, ",%.4f", v);
    for (const auto& p : s.predicted_mm)
      for (double v : p) std::fprintf(f, ",%.4f", v);
    for (double v : s.error_measured_mm) std::fprintf(f, ",%.4f", v);
    for (double v : s.error_true_mm) std::fprintf(f, ",%.4f", v);
    std::fprintf(f, ",%d,%d,%d,%.4f\n", s.experts_learned, s.experts_hybrid, s.in_contact ? 1 : 0,
                 s.tip_force_n);
  }
  return std::fclose(f) == 0;
}

}  // namespace ogpoe::ctr::experiments
