// Measures the simulated CTR: solver convergence and cost, and the analytical model's error
// against the true robot over the experiment trajectories. Prints a plain-text report.
//   ogpoe_ctr_report            (all sections)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ctr/em_sensor.hpp"
#include "ogpoe/ctr/trajectory.hpp"
#include "ogpoe/ctr/true_robot.hpp"

using namespace ogpoe::ctr;
using Clock = std::chrono::steady_clock;

namespace {
struct Stats {
  double mean = 0, std = 0, max = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) {
    s.std += (x - s.mean) * (x - s.mean);
    s.max = std::max(s.max, x);
  }
  s.std = std::sqrt(s.std / static_cast<double>(v.size()));
  return s;
}
}  // namespace

int main() {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  const JointVector home = rucker2010_home();
  CosseratModel model(d);
  TipState tip;
  ogpoe::Status s = model.solve(home, tip);
  std::printf("home tip [%.3f %.3f %.3f] mm (%s)\n", 1e3 * tip.position_m.x(),
              1e3 * tip.position_m.y(), 1e3 * tip.position_m.z(), ogpoe::to_string(s));

  // Cold solves at random configurations within the limits.
  Rng rng(7);
  int fails = 0, max_it = 0;
  std::vector<double> t_cold;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 a(lim.alpha_min_rad + (lim.alpha_max_rad - lim.alpha_min_rad) * rng.uniform(),
                 lim.alpha_min_rad + (lim.alpha_max_rad - lim.alpha_min_rad) * rng.uniform(),
                 lim.alpha_min_rad + (lim.alpha_max_rad - lim.alpha_min_rad) * rng.uniform());
    const JointVector q = JointLimits::from_tip_coordinates(
        d, lim.tip3_min_m + (lim.tip3_max_m - lim.tip3_min_m) * rng.uniform(),
        lim.gap23_min_m + (lim.gap23_max_m - lim.gap23_min_m) * rng.uniform(),
        lim.gap12_min_m + (lim.gap12_max_m - lim.gap12_min_m) * rng.uniform(), a);
    model.reset_guess();
    const auto t0 = Clock::now();
    s = model.solve(q, tip);
    t_cold.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    if (s != ogpoe::Status::Ok) ++fails;
    max_it = std::max(max_it, tip.iterations);
  }
  std::sort(t_cold.begin(), t_cold.end());
  std::printf("cold solves: %d/2000 failed, max iterations %d, median %.1f us, p99 %.1f us\n",
              fails, max_it, t_cold[1000], t_cold[1980]);

  // Workspace trajectory, two passes: analytical (warm-started) vs true robot.
  std::vector<JointVector> traj(kWorkspacePoints);
  workspace_trajectory(d, lim, traj.data(), kWorkspacePoints);
  TrueRobot robot(d, default_true_robot_params());
  model.reset_guess();
  std::vector<double> err, t_warm;
  double max_jump = 0, max_true_jump = 0;
  Vec3 prev = Vec3::Zero(), prev_true = Vec3::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    for (int k = 0; k < kWorkspacePoints; ++k) {
      const auto t0 = Clock::now();
      s = model.solve(traj[static_cast<std::size_t>(k)], tip);
      t_warm.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      TipState truth;
      const ogpoe::Status st = robot.move_to(traj[static_cast<std::size_t>(k)], truth);
      if (s != ogpoe::Status::Ok || st != ogpoe::Status::Ok) std::printf("solve failed at %d\n", k);
      err.push_back(1e3 * (truth.position_m - tip.position_m).norm());
      if (k > 0 || pass > 0) {
        max_jump = std::max(max_jump, (tip.position_m - prev).norm());
        max_true_jump = std::max(max_true_jump, (truth.position_m - prev_true).norm());
      }
      prev = tip.position_m;
      prev_true = truth.position_m;
    }
  }
  const Stats e = stats(err);
  std::sort(t_warm.begin(), t_warm.end());
  std::printf("workspace trajectory (2 x %d): analytical error %.2f +- %.2f mm (max %.2f)\n",
              kWorkspacePoints, e.mean, e.std, e.max);
  std::printf("  max tip step between points: model %.2f mm, true %.2f mm\n", 1e3 * max_jump,
              1e3 * max_true_jump);
  std::printf("  warm solves: median %.1f us, p99 %.1f us, max %.1f us\n",
              t_warm[t_warm.size() / 2], t_warm[t_warm.size() * 99 / 100], t_warm.back());

  // Random workspace samples (cold, both models).
  std::vector<double> err_ws;
  for (int k = 0; k < 500; ++k) {
    const Vec3 a(lim.alpha_min_rad + (lim.alpha_max_rad - lim.alpha_min_rad) * rng.uniform(),
                 lim.alpha_min_rad + (lim.alpha_max_rad - lim.alpha_min_rad) * rng.uniform(),
                 lim.alpha_min_rad + (lim.alpha_max_rad - lim.alpha_min_rad) * rng.uniform());
    const JointVector q = JointLimits::from_tip_coordinates(
        d, lim.tip3_min_m + (lim.tip3_max_m - lim.tip3_min_m) * rng.uniform(),
        lim.gap23_min_m + (lim.gap23_max_m - lim.gap23_min_m) * rng.uniform(),
        lim.gap12_min_m + (lim.gap12_max_m - lim.gap12_min_m) * rng.uniform(), a);
    model.reset_guess();
    robot.reset();
    TipState truth;
    if (model.solve(q, tip) == ogpoe::Status::Ok && robot.move_to(q, truth) == ogpoe::Status::Ok)
      err_ws.push_back(1e3 * (truth.position_m - tip.position_m).norm());
  }
  const Stats ews = stats(err_ws);
  std::printf("random workspace samples (%zu): analytical error %.2f +- %.2f mm (max %.2f)\n",
              err_ws.size(), ews.mean, ews.std, ews.max);

  // Near-home samples.
  JointVector init[kInitialSamples];
  near_home_samples(home, 42, init, kInitialSamples);
  std::vector<double> err_h;
  model.reset_guess();
  robot.reset();
  for (const JointVector& q : init) {
    TipState truth;
    model.solve(q, tip);
    robot.move_to(q, truth);
    err_h.push_back(1e3 * (truth.position_m - tip.position_m).norm());
  }
  const Stats eh = stats(err_h);
  std::printf("near-home samples (%d): analytical error %.2f +- %.2f mm\n", kInitialSamples,
              eh.mean, eh.std);

  // Triangle with the obstacle on the first pass.
  const JointVector center = triangle_center_joints(d);
  const Triangle tri = default_triangle(robot, center);
  std::vector<JointVector> tq(static_cast<std::size_t>(tri.count()));
  const auto t0 = Clock::now();
  s = triangle_trajectory(robot, lim, tri, center, tq.data());
  std::printf("triangle IK: %s (%.2f s for %d points)\n", ogpoe::to_string(s),
              std::chrono::duration<double>(Clock::now() - t0).count(), tri.count());
  if (s == ogpoe::Status::Ok) {
    const ContactPlane wall = triangle_obstacle(tri);
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 0)
        robot.set_obstacle(wall);
      else
        robot.clear_obstacle();
      std::vector<double> err_t, path_dev;
      int contacts = 0;
      double max_force = 0;
      model.reset_guess();
      for (int k = 0; k < tri.count(); ++k) {
        TipState truth;
        model.solve(tq[static_cast<std::size_t>(k)], tip);
        if (robot.move_to(tq[static_cast<std::size_t>(k)], truth) != ogpoe::Status::Ok)
          std::printf("true solve failed at %d\n", k);
        if (truth.in_contact) ++contacts;
        max_force = std::max(max_force, truth.tip_force_n.norm());
        err_t.push_back(1e3 * (truth.position_m - tip.position_m).norm());
        path_dev.push_back(1e3 * (truth.position_m - tri.point(k)).norm());
      }
      const Stats et = stats(err_t), pd = stats(path_dev);
      std::printf(
          "triangle pass %d: contact at %d/%d points, max force %.3f N, analytical error "
          "%.2f +- %.2f mm (max %.2f), true tip off the triangle %.2f mm max\n",
          pass + 1, contacts, tri.count(), max_force, et.mean, et.std, et.max, pd.max);
    }
  }
  return 0;
}
