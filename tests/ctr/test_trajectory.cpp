// Experiment trajectories: near-home samples, the 600-point workspace path, the IK triangle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ctr/trajectory.hpp"

namespace {

using namespace ogpoe::ctr;
using ogpoe::Status;

constexpr double kDeg = 3.14159265358979 / 180.0;

TEST(CtrTrajectory, NearHomeSamplesStayInTheirBoxAndLimits) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  const JointVector home = rucker2010_home();
  JointVector s[kInitialSamples], again[kInitialSamples];
  near_home_samples(home, 7, s, kInitialSamples);
  near_home_samples(home, 7, again, kInitialSamples);
  Vec3 max_dbeta = Vec3::Zero(), max_dalpha = Vec3::Zero();
  for (int k = 0; k < kInitialSamples; ++k) {
    const JointVector dq = s[k] - home;
    EXPECT_LE(dq.head<3>().cwiseAbs().maxCoeff(), 2.5e-3);
    EXPECT_LE(dq.tail<3>().cwiseAbs().maxCoeff(), 5.0 * kDeg);
    EXPECT_TRUE(lim.contains(d, s[k]));
    EXPECT_EQ(s[k], again[k]);
    max_dbeta = max_dbeta.cwiseMax(dq.head<3>().cwiseAbs());
    max_dalpha = max_dalpha.cwiseMax(dq.tail<3>().cwiseAbs());
  }
  EXPECT_GT(max_dbeta.minCoeff(), 2.0e-3);  // the box is actually used
  EXPECT_GT(max_dalpha.minCoeff(), 4.0 * kDeg);
}

TEST(CtrTrajectory, WorkspaceTrajectoryIsSmoothClosedWithinLimitsAndCoversTheWorkspace) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  std::vector<JointVector> t(kWorkspacePoints);
  workspace_trajectory(d, lim, t.data(), kWorkspacePoints);
  double max_dbeta = 0.0, max_dalpha = 0.0;
  JointVector lo = t[0], hi = t[0];
  for (int k = 0; k < kWorkspacePoints; ++k) {
    EXPECT_TRUE(lim.contains(d, t[static_cast<std::size_t>(k)])) << k;
    const JointVector dq = t[static_cast<std::size_t>((k + 1) % kWorkspacePoints)] -
                           t[static_cast<std::size_t>(k)];  // includes the wrap-around
    max_dbeta = std::max(max_dbeta, dq.head<3>().cwiseAbs().maxCoeff());
    max_dalpha = std::max(max_dalpha, dq.tail<3>().cwiseAbs().maxCoeff());
    lo = lo.cwiseMin(t[static_cast<std::size_t>(k)]);
    hi = hi.cwiseMax(t[static_cast<std::size_t>(k)]);
  }
  EXPECT_LT(max_dbeta, 1.2e-3);  // measured 1.005 mm (tube 1 sums three limit coordinates)
  EXPECT_LT(max_dalpha, 3.5 * kDeg);
  // Coverage: the outer tip travels 90 % of its range; the set rotates over more than 180 deg.
  EXPECT_GT(hi[2] - lo[2], 0.85 * (lim.tip3_max_m - lim.tip3_min_m));
  EXPECT_GT(hi[5] - lo[5], 3.14159265358979);
  // and the tip sweeps a volume of centimetres in every direction.
  CosseratModel model(d);
  Vec3 tlo = Vec3::Constant(1.0), thi = Vec3::Constant(-1.0);
  for (const JointVector& q : t) {
    TipState tip;
    ASSERT_EQ(model.solve(q, tip), Status::Ok);
    tlo = tlo.cwiseMin(tip.position_m);
    thi = thi.cwiseMax(tip.position_m);
  }
  EXPECT_GT((thi - tlo).minCoeff(), 0.03);
}

TEST(CtrTrajectory, TriangleIsTracedByTheTrueRobotAndTheObstacleCutsACorner) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  TrueRobot robot(d, default_true_robot_params());
  const JointVector center = triangle_center_joints(d);
  ASSERT_TRUE(lim.contains(d, center));
  const Triangle tri = default_triangle(robot, center);
  std::vector<JointVector> q(static_cast<std::size_t>(tri.count()));
  std::vector<Vec3> targets(static_cast<std::size_t>(tri.count()));
  ASSERT_EQ(triangle_trajectory(robot, lim, tri, center, q.data(), targets.data()), Status::Ok);
  for (int i = 0; i < 3; ++i) {  // equilateral, 12 mm circumradius, in a z = const plane
    const Vec3 e = tri.vertices_m[(i + 1) % 3] - tri.vertices_m[i];
    EXPECT_NEAR(e.norm(), 12e-3 * std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(e.z(), 0.0, 1e-15);
  }
  double max_step = 0.0;
  for (int k = 0; k < tri.count(); ++k) {
    const JointVector& qk = q[static_cast<std::size_t>(k)];
    EXPECT_TRUE(lim.contains(d, qk));
    Vec3 tip;
    ASSERT_EQ(robot.static_tip(qk, tip), Status::Ok);
    EXPECT_LT((tip - targets[static_cast<std::size_t>(k)]).norm(), 1e-5);
    if (k > 0) max_step = std::max(max_step, (qk - q[static_cast<std::size_t>(k - 1)]).norm());
  }
  EXPECT_LT(max_step, 0.05);  // a continuous joint path, no IK branch flips
  const ContactPlane wall = triangle_obstacle(tri);
  EXPECT_NEAR(wall.penetration_m(tri.vertices_m[1]), 8e-3, 1e-12);
  EXPECT_LT(wall.penetration_m(tri.vertices_m[0]), 0.0);
  EXPECT_LT(wall.penetration_m(tri.vertices_m[2]), 0.0);
}

}  // namespace
