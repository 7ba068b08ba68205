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
  for (int k = 0; k < 300; ++k) {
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
