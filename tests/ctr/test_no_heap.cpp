// Every run-time call of the CTR simulation is allocation-free (fixed-size Eigen, no containers).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "alloc_counter.hpp"
#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ctr/em_sensor.hpp"
#include "ogpoe/ctr/trajectory.hpp"
#include "ogpoe/ctr/true_robot.hpp"

namespace {

using namespace ogpoe::ctr;
using ogpoe::Status;

TEST(CtrNoHeap, SolvesSensorAndTrajectoriesDoNotAllocate) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  static CosseratModel model(d);
  static TrueRobot robot(d, default_true_robot_params());
  static EmSensor sensor;
  static JointVector traj[kWorkspacePoints];
  static JointVector init[kInitialSamples];
  static JointVector tri_q[300];
  const JointVector center = triangle_center_joints(d);
  Eigen::internal::set_is_malloc_allowed(false);
  std::uint64_t count = 0;
  {
    ogpoe::test::AllocationScope scope;
    workspace_trajectory(d, lim, traj, kWorkspacePoints);
    near_home_samples(rucker2010_home(), 1, init, kInitialSamples);
    TipState tip;
    Eigen::Matrix<double, 3, 6> jac;
    for (int k = 0; k < 50; ++k) {
      EXPECT_EQ(model.solve(traj[k], tip), Status::Ok);
      EXPECT_EQ(robot.move_to(traj[k], tip), Status::Ok);
      if (sensor.due(static_cast<std::uint64_t>(k) * 1000u))
        (void)sensor.measure(static_cast<std::uint64_t>(k) * 1000u, tip.position_m);
    }
    model.reset_guess();
    EXPECT_EQ(model.solve(traj[300], tip), Status::Ok);  // cold start with continuation
    EXPECT_EQ(model.tip_jacobian(traj[300], jac), Status::Ok);
    EXPECT_EQ(model.solve_loaded(traj[300], Vec3(0.05, 0.0, 0.0), tip), Status::Ok);
    const Triangle tri = default_triangle(robot, center);
    EXPECT_EQ(triangle_trajectory(robot, lim, tri, center, tri_q), Status::Ok);
    robot.set_obstacle(triangle_obstacle(tri));
    for (int k = 90; k < 130; ++k) EXPECT_EQ(robot.move_to(tri_q[k], tip), Status::Ok);
    count = scope.count();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(count, 0u);
}

}  // namespace
