// Newton convergence across the workspace: cold solves at random configurations within the limits
// and warm (path-following) solves along the experiment trajectory.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "ctr_test_util.hpp"
#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ctr/trajectory.hpp"

namespace {

using namespace ogpoe::ctr;
using ogpoe::Status;

TEST(CtrConvergence, ColdSolvesConvergeEverywhereInTheLimits) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  CosseratModel model(d);
  Rng rng(31);
  int worst_iterations = 0;
  for (int k = 0; k < 200; ++k) {  // (ogpoe_ctr_report runs 2000)
    const JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    ASSERT_TRUE(lim.contains(d, q));
    model.reset_guess();
    TipState tip;
    ASSERT_EQ(model.solve(q, tip), Status::Ok) << "sample " << k;
    // Check the residual independently of the solver's own bookkeeping.
    Vec3 r;
    Eigen::Matrix3d jac;
    model.torsion_residual(q, tip.base_torsion_per_m, r, jac);
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-9) << "sample " << k;
    EXPECT_LT(tip.residual, 1e-9);
    worst_iterations = std::max(worst_iterations, tip.iterations);
  }
  // Bounded: a cold start opens the relative rotations in at most kMaxSubsteps stages of a few
  // Newton iterations each (measured worst case 123 in 2000 samples).
  EXPECT_LE(worst_iterations, 4 * SolverOptions::kMaxSubsteps);
}

TEST(CtrConvergence, PathFollowingAlongTheWorkspaceTrajectoryIsCheapAndContinuous) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  std::vector<JointVector> traj(kWorkspacePoints);
  workspace_trajectory(d, lim, traj.data(), kWorkspacePoints);
  CosseratModel model(d);
  TipState tip;
  ASSERT_EQ(model.solve(traj[0], tip), Status::Ok);
  Vec3 prev = tip.position_m;
  int worst = 0;
  double max_step = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    for (const JointVector& q : traj) {
      ASSERT_EQ(model.solve(q, tip), Status::Ok);
      EXPECT_LT(tip.residual, 1e-9);
      worst = std::max(worst, tip.iterations);
      max_step = std::max(max_step, (tip.position_m - prev).norm());
      prev = tip.position_m;
    }
  }
  EXPECT_LE(worst, 12);       // measured 6 (1-2 sub-steps of 2-4 iterations)
  EXPECT_LT(max_step, 4e-3);  // measured 2.3 mm: no jump to another equilibrium branch
}

TEST(CtrConvergence, RejectsBadJointValues) {
  const RobotDesign d = rucker2010_design();
  CosseratModel model(d);
  TipState tip;
  JointVector q = rucker2010_home();
  q[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(model.solve(q, tip), Status::NonFiniteInput);
  q = rucker2010_home();
  q[2] = 0.01;  // a carriage in front of the plate: outside the model
  EXPECT_EQ(model.solve(q, tip), Status::InvalidArgument);
  EXPECT_EQ(model.solve(rucker2010_home(), tip), Status::Ok);
}

}  // namespace

namespace {

TEST(CtrConvergence, RealTimeOptionsBoundTheWorkAndStillTrackTheTrajectory) {
  const RobotDesign d = rucker2010_design();
  std::vector<JointVector> traj(3 * kWorkspacePoints);  // finer than the experiment's spacing
  workspace_trajectory(d, JointLimits{}, traj.data(), static_cast<int>(traj.size()));
  SolverOptions rt;
  rt.allow_cold_restart = false;
  rt.max_substeps = 2;
  rt.max_iterations = 8;
  CosseratModel bounded(d, rt), reference(d);
  for (const JointVector& q : traj) {
    TipState a, b;
    ASSERT_EQ(bounded.solve(q, a), Status::Ok);
    ASSERT_EQ(reference.solve(q, b), Status::Ok);
    EXPECT_LE(a.iterations, rt.max_substeps * rt.max_iterations);
    EXPECT_LT((a.position_m - b.position_m).norm(), 1e-9);  // same branch, same answer
  }
}

TEST(CtrConvergence, BackboneEndsAtTheTipAndHasTheRightLength) {
  const RobotDesign d = rucker2010_design();
  CosseratModel model(d);
  const JointVector q = rucker2010_home() + (JointVector() << 0, 0, 0, 0.6, -0.4, 0.1).finished();
  TipState tip;
  ASSERT_EQ(model.solve(q, tip), Status::Ok);
  static Backbone bb;
  model.backbone(q, bb);
  ASSERT_EQ(bb.count, 6 * model.options().steps_per_segment + 1);
  EXPECT_EQ(bb.points_m[0], Vec3::Zero());
  EXPECT_LT((bb.points_m[bb.count - 1] - tip.position_m).norm(), 1e-15);
  double chord = 0.0;
  for (int k = 1; k < bb.count; ++k) chord += (bb.points_m[k] - bb.points_m[k - 1]).norm();
  const double length = q[0] + d.tubes[0].length_m;  // tube 1's tip is the distal end
  EXPECT_LT(chord, length + 1e-9);                   // chords are shorter than the arc...
  EXPECT_GT(chord, length * (1.0 - 1e-3));           // ...but not by much at this resolution
}

}  // namespace
