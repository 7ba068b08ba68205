#include "ctr_experiments.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>

#include "ctr_models.hpp"
#include "data_mean.hpp"
#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ctr/em_sensor.hpp"
#include "ogpoe/ctr/trajectory.hpp"
#include "ogpoe/ctr/true_robot.hpp"

namespace ogpoe::ctr::experiments {
namespace {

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
    mean_ctx_.model = &hybrid_solver_;
    learned_fit_ = attach_fit_workspace(o, *learned_);
    hybrid_fit_ = attach_fit_workspace(o, *hybrid_);
    learned_config_ = model_config(o, offset, o.learned_fit);
    learned_mean_ = o.learned_mean;
    Model::Config hc = model_config(o, offset, o.hybrid_fit);
    hc.mean_function.fn = &CosseratMean::evaluate;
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
    // The prior mean is fitted on the initial batch and then frozen: the experts learn
    // y - m(q), so a later change of m would shift every prediction by the change, also where
    // the experts have data (measured: refreshing a linear fit every 50 samples, 21 mm error).
    fitter_ = std::make_unique<MeanFitter>(learned_mean_, learned_config_.input_offset.data(),
                                           learned_config_.input_scale.data());
    fitter_->add(X.data(), Y.data(), n);
    fitter_->refit();
    mean_params_ = fitter_->params();
    learned_config_.mean_function.fn = &MeanParams::evaluate;
    learned_config_.mean_function.context = &mean_params_;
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
    result_.failed_solves += static_cast<int>(mean_ctx_.failures);
    if (std::getenv("OGPOE_CTR_DIAG") != nullptr) {  // the experts' hyperparameters
      for (const Model* m : {learned_.get(), hybrid_.get()})
        for (int k = 0; k < m->experts(); ++k) {
          const auto& h = m->expert(k).hyper;
          std::printf("expert %d: sf2 %.3g sn2 %.3g n %ld ell", k, std::exp(h.kernel.log_sf2),
                      std::exp(h.log_sn2), m->expert(k).samples_seen);
          for (int d = 0; d < 6; ++d) std::printf(" %.3g", std::exp(h.kernel.log_ell(d)));
          std::printf("\n");
        }
    }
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
  std::unique_ptr<Model::HyperFit> learned_fit_, hybrid_fit_;  ///< --config default only
  CosseratMean mean_ctx_{};
  Model::Config learned_config_;
  std::unique_ptr<MeanFitter> fitter_;
  MeanParams mean_params_;
  LearnedMean learned_mean_ = LearnedMean::Constant;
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

Quantiles quantiles(std::vector<double> v) {
  Quantiles q;
  q.count = static_cast<long>(v.size());
  if (v.empty()) return q;
  std::sort(v.begin(), v.end());
  for (double x : v) q.mean += x;
  q.mean /= static_cast<double>(v.size());
  const auto at = [&](double f) {
    return v[static_cast<std::size_t>(f * static_cast<double>(v.size() - 1) + 0.5)];
  };
  q.median = at(0.5);
  q.p99 = at(0.99);
  q.max = v.back();
  return q;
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
