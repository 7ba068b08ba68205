// Cost of one CTR Cosserat solve (the analytical model is evaluated at ~1 kHz in the RT loop).
// Each benchmark times every call and reports median, p99 and max (us) as counters, besides
// Google Benchmark's mean. Run: build/<dir>/tests/bench/ogpoe_bench_ctr
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ctr/trajectory.hpp"
#include "ogpoe/ctr/true_robot.hpp"

namespace {

using namespace ogpoe::ctr;
using Clock = std::chrono::steady_clock;

std::vector<JointVector> trajectory(int points) {
  std::vector<JointVector> t(static_cast<std::size_t>(points));
  workspace_trajectory(rucker2010_design(), JointLimits{}, t.data(), points);
  return t;
}

void report(benchmark::State& state, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  const std::size_t n = us.size();
  state.counters["median_us"] = us[n / 2];
  state.counters["p99_us"] = us[std::min(n - 1, n * 99 / 100)];
  state.counters["max_us"] = us.back();
}

template <class F>
void timed_loop(benchmark::State& state, F&& f) {
  std::vector<double> us;
  us.reserve(1 << 20);
  for (auto _ : state) {
    const auto t0 = Clock::now();
    f();
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  report(state, us);
}

// Prediction along a path: the argument is the number of points of the 600-point experiment
// path's geometry (600 = the experiment's spacing, 6000 = ten times finer, as at 1 kHz).
void BM_CtrSolvePathFollowing(benchmark::State& state) {
  const auto traj = trajectory(static_cast<int>(state.range(0)));
  CosseratModel model(rucker2010_design());
  TipState tip;
  std::size_t k = 0;
  model.solve(traj[0], tip);
  timed_loop(state, [&] {
    benchmark::DoNotOptimize(model.solve(traj[k], tip));
    k = (k + 1) % traj.size();
  });
}
BENCHMARK(BM_CtrSolvePathFollowing)->Arg(600)->Arg(6000);

// One dual-number shot of the six torsion states (the unit of Newton work in free space).
void BM_CtrTorsionShot(benchmark::State& state) {
  const auto traj = trajectory(600);
  const CosseratModel model(rucker2010_design());
  Vec3 r;
  Eigen::Matrix3d jac;
  std::size_t k = 0;
  timed_loop(state, [&] {
    model.torsion_residual(traj[k], Vec3(0.5, -0.3, 0.1), r, jac);
    benchmark::DoNotOptimize(r);
    k = (k + 1) % traj.size();
  });
}
BENCHMARK(BM_CtrTorsionShot);

void BM_CtrSolveCold(benchmark::State& state) {
  const auto traj = trajectory(600);
  CosseratModel model(rucker2010_design());
  TipState tip;
  std::size_t k = 0;
  timed_loop(state, [&] {
    model.reset_guess();
    benchmark::DoNotOptimize(model.solve(traj[k], tip));
    k = (k + 37) % traj.size();
  });
}
BENCHMARK(BM_CtrSolveCold);

void BM_CtrSolveLoaded(benchmark::State& state) {
  const auto traj = trajectory(600);
  CosseratModel model(rucker2010_design());
  TipState tip;
  std::size_t k = 0;
  timed_loop(state, [&] {
    benchmark::DoNotOptimize(model.solve_loaded(traj[k], Vec3(0.05, -0.02, 0.0), tip));
    k = (k + 1) % traj.size();
  });
}
BENCHMARK(BM_CtrSolveLoaded);

void BM_CtrTipJacobian(benchmark::State& state) {
  const auto traj = trajectory(600);
  CosseratModel model(rucker2010_design());
  Eigen::Matrix<double, 3, 6> jac;
  std::size_t k = 0;
  timed_loop(state, [&] {
    benchmark::DoNotOptimize(model.tip_jacobian(traj[k], jac));
    k = (k + 1) % traj.size();
  });
}
BENCHMARK(BM_CtrTipJacobian);

void BM_CtrTrueRobotTriangleWithObstacle(benchmark::State& state) {
  const RobotDesign d = rucker2010_design();
  TrueRobot robot(d, default_true_robot_params());
  const JointVector center = triangle_center_joints(d);
  const Triangle tri = default_triangle(robot, center);
  std::vector<JointVector> q(static_cast<std::size_t>(tri.count()));
  triangle_trajectory(robot, JointLimits{}, tri, center, q.data());
  robot.set_obstacle(triangle_obstacle(tri));
  TipState tip;
  std::size_t k = 0;
  timed_loop(state, [&] {
    benchmark::DoNotOptimize(robot.move_to(q[k], tip));
    k = (k + 1) % q.size();
  });
}
BENCHMARK(BM_CtrTrueRobotTriangleWithObstacle);

}  // namespace
