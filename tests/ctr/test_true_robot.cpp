// The "true" robot: the analytical model's error sits in the paper's band (4.8 +- 1.5 mm free
// space), each unmodelled effect does what it claims, and the obstacle loads the tip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ctr/trajectory.hpp"
#include "ogpoe/ctr/true_robot.hpp"

namespace {

using namespace ogpoe::ctr;
using ogpoe::Status;

struct ErrorStats {
  double mean = 0.0, std = 0.0, max = 0.0;
};

ErrorStats stats(const std::vector<double>& e) {
  ErrorStats s;
  for (double x : e) s.mean += x;
  s.mean /= static_cast<double>(e.size());
  for (double x : e) {
    s.std += (x - s.mean) * (x - s.mean);
    s.max = std::max(s.max, x);
  }
  s.std = std::sqrt(s.std / static_cast<double>(e.size()));
  return s;
}

TrueRobotParams no_perturbation() {
  TrueRobotParams p;
  p.curvature_scale = p.bending_stiffness_scale = p.torsional_stiffness_scale = Vec3::Ones();
  p.beta_offset_m = p.alpha_offset_rad = p.backlash_rad = Vec3::Zero();
  p.base_rotation_rad = p.base_translation_m = Vec3::Zero();
  return p;
}

TEST(CtrTrueRobot, AnalyticalErrorOverTheWorkspaceTrajectoryIsInThePaperBand) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  std::vector<JointVector> traj(kWorkspacePoints);
  workspace_trajectory(d, lim, traj.data(), kWorkspacePoints);
  CosseratModel model(d);
  TrueRobot robot(d, default_true_robot_params());
  std::vector<double> err_mm;
  for (int pass = 0; pass < 2; ++pass) {
    for (const JointVector& q : traj) {
      TipState predicted, truth;
      ASSERT_EQ(model.solve(q, predicted), Status::Ok);
      ASSERT_EQ(robot.move_to(q, truth), Status::Ok);
      err_mm.push_back(1e3 * (truth.position_m - predicted.position_m).norm());
    }
  }
  const ErrorStats s = stats(err_mm);
  // Paper: 4.8 +- 1.52 mm. Measured here: 4.77 +- 1.53 mm (max 7.7 mm).
  EXPECT_GT(s.mean, 4.3);
  EXPECT_LT(s.mean, 5.3);
  EXPECT_GT(s.std, 1.0);
  EXPECT_LT(s.std, 2.0);
  EXPECT_LT(s.max, 10.0);
}

TEST(CtrTrueRobot, AnalyticalErrorNearHomeIsMillimetres) {
  const RobotDesign d = rucker2010_design();
  JointVector init[kInitialSamples];
  near_home_samples(rucker2010_home(), 42, init, kInitialSamples);
  CosseratModel model(d);
  TrueRobot robot(d, default_true_robot_params());
  std::vector<double> err_mm;
  for (const JointVector& q : init) {
    TipState predicted, truth;
    ASSERT_EQ(model.solve(q, predicted), Status::Ok);
    ASSERT_EQ(robot.move_to(q, truth), Status::Ok);
    err_mm.push_back(1e3 * (truth.position_m - predicted.position_m).norm());
  }
  const ErrorStats s = stats(err_mm);
  EXPECT_GT(s.mean, 2.5);  // measured 3.46 +- 0.17 mm
  EXPECT_LT(s.mean, 4.5);
}

TEST(CtrTrueRobot, WithoutPerturbationsItIsTheAnalyticalModel) {
  const RobotDesign d = rucker2010_design();
  CosseratModel model(d);
  TrueRobot robot(d, no_perturbation());
  std::vector<JointVector> traj(kWorkspacePoints);
  workspace_trajectory(d, JointLimits{}, traj.data(), kWorkspacePoints);
  for (int k = 0; k < kWorkspacePoints; k += 7) {
    TipState a, b;
    ASSERT_EQ(model.solve(traj[static_cast<std::size_t>(k)], a), Status::Ok);
    ASSERT_EQ(robot.move_to(traj[static_cast<std::size_t>(k)], b), Status::Ok);
    EXPECT_LT((a.position_m - b.position_m).norm(), 1e-12);
  }
}

TEST(CtrTrueRobot, BacklashMakesTheRotationDependOnTheDirectionOfApproach) {
  const RobotDesign d = rucker2010_design();
  TrueRobotParams p = no_perturbation();
  p.backlash_rad = Vec3(0.04, 0.04, 0.04);
  TrueRobot robot(d, p);
  const JointVector target =
      rucker2010_home() + (JointVector() << 0, 0, 0, 0.3, -0.2, 0.1).finished();
  TipState from_below, from_above;
  JointVector q = target;
  q.tail<3>().array() -= 0.2;
  ASSERT_EQ(robot.move_to(q, from_below), Status::Ok);
  ASSERT_EQ(robot.move_to(target, from_below), Status::Ok);
  const Vec3 alpha_below = robot.delivered_joints().tail<3>();
  q = target;
  q.tail<3>().array() += 0.2;
  ASSERT_EQ(robot.move_to(q, from_above), Status::Ok);
  ASSERT_EQ(robot.move_to(target, from_above), Status::Ok);
  const Vec3 alpha_above = robot.delivered_joints().tail<3>();
  // Approaching from below the stage lags by half the play, from above it leads by half.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(alpha_below[i], target[3 + i] - 0.02, 1e-12);
    EXPECT_NEAR(alpha_above[i], target[3 + i] + 0.02, 1e-12);
  }
  EXPECT_GT((from_below.position_m - from_above.position_m).norm(), 1e-3);
  // Within the play a small reversal (we arrived moving down; now step up) does not move it.
  q = target;
  q[3] += 0.01;
  ASSERT_EQ(robot.move_to(q, from_above), Status::Ok);
  EXPECT_NEAR(robot.delivered_joints()[3], alpha_above[0], 1e-12);
}

TEST(CtrTrueRobot, CalibrationOffsetsAndBaseTransformAreApplied) {
  const RobotDesign d = rucker2010_design();
  TrueRobotParams p = no_perturbation();
  p.beta_offset_m = Vec3(1e-3, -1e-3, 0.5e-3);
  p.alpha_offset_rad = Vec3(0.02, -0.01, 0.03);
  p.base_rotation_rad = Vec3(0.01, 0.02, -0.03);
  p.base_translation_m = Vec3(1e-3, 2e-3, -1e-3);
  TrueRobot robot(d, p);
  CosseratModel model(d);
  const JointVector q = rucker2010_home() + (JointVector() << 0, 0, 0, 0.4, 0.1, -0.3).finished();
  TipState truth, nominal;
  ASSERT_EQ(robot.move_to(q, truth), Status::Ok);
  JointVector shifted = q;
  shifted.head<3>() += p.beta_offset_m;
  shifted.tail<3>() += p.alpha_offset_rad;
  ASSERT_EQ(model.solve(shifted, nominal), Status::Ok);
  const Mat3 r = Eigen::AngleAxisd(p.base_rotation_rad.norm(), p.base_rotation_rad.normalized())
                     .toRotationMatrix();
  EXPECT_LT((truth.position_m - (r * nominal.position_m + p.base_translation_m)).norm(), 1e-12);
}

TEST(CtrTrueRobot, ClearanceStraighteningReducesTheBending) {
  // Lower effective precurvature: the fully aligned robot bends less (tip closer to the axis).
  const RobotDesign d = rucker2010_design();
  TrueRobotParams p = no_perturbation();
  p.curvature_scale = default_true_robot_params().curvature_scale;
  TrueRobot robot(d, p);
  CosseratModel model(d);
  TipState truth, nominal;
  ASSERT_EQ(robot.move_to(rucker2010_home(), truth), Status::Ok);
  ASSERT_EQ(model.solve(rucker2010_home(), nominal), Status::Ok);
  EXPECT_LT(truth.position_m.head<2>().norm(), nominal.position_m.head<2>().norm() - 1e-3);
}

TEST(CtrTrueRobot, ObstacleOnTheTrianglePathLoadsTheTip) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  TrueRobot robot(d, default_true_robot_params());
  const Triangle tri = default_triangle(robot, triangle_center_joints(d));
  std::vector<JointVector> q(static_cast<std::size_t>(tri.count()));
  ASSERT_EQ(triangle_trajectory(robot, lim, tri, triangle_center_joints(d), q.data()), Status::Ok);
  const ContactPlane wall = triangle_obstacle(tri);
  robot.set_obstacle(wall);
  CosseratModel model(d);
  int contacts = 0;
  std::vector<double> err_loaded, err_free;
  for (int k = 0; k < tri.count(); ++k) {
    TipState truth, predicted;
    ASSERT_EQ(robot.move_to(q[static_cast<std::size_t>(k)], truth), Status::Ok);
    ASSERT_EQ(model.solve(q[static_cast<std::size_t>(k)], predicted), Status::Ok);
    const double pen = wall.penetration_m(truth.position_m);
    if (truth.in_contact) {
      ++contacts;
      EXPECT_GT(truth.tip_force_n.dot(wall.normal), 0.0);  // the wall pushes, never pulls
      EXPECT_NEAR(truth.tip_force_n.norm(), wall.stiffness_n_per_m * pen, 1e-8);
      err_loaded.push_back(1e3 * (truth.position_m - predicted.position_m).norm());
    } else {
      EXPECT_LE(pen, 0.0);
    }
  }
  // The wall cuts the corner at vertex 1 by 8 mm: about a third of the path is in contact.
  EXPECT_GT(contacts, tri.count() / 5);
  EXPECT_LT(contacts, tri.count() / 2);
  // Without the wall the same commands never touch it... and the model error under load grows.
  robot.clear_obstacle();
  for (int k = 0; k < tri.count(); ++k) {
    TipState truth, predicted;
    ASSERT_EQ(robot.move_to(q[static_cast<std::size_t>(k)], truth), Status::Ok);
    EXPECT_FALSE(truth.in_contact);
  }
  const ErrorStats loaded = stats(err_loaded);
  EXPECT_GT(loaded.max, 8.0);  // measured 10.7 mm: the unknown load the learned model must absorb
}

}  // namespace
