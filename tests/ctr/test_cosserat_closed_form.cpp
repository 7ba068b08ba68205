// The Cosserat solver against closed-form cases: a single precurved tube is a circular arc of its
// precurvature; two torsionally rigid tubes form an arc of the stiffness-weighted mean curvature
// (Dupont et al. 2010, eq. for the torsionally rigid model); plus physical invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ctr_test_util.hpp"
#include "ogpoe/ctr/cosserat.hpp"
#include "ogpoe/ctr/trajectory.hpp"

namespace {

using namespace ogpoe::ctr;
using ogpoe::Status;

// Tip of a circular arc of curvature vector u = (ux, uy) (Bishop frame, constant), length L,
// starting at (0, 0, s0) along +z. R' = R[u]x bends the tangent towards (uy, -ux, 0).
Vec3 arc_tip(double ux, double uy, double length, double s0) {
  const double k = std::hypot(ux, uy);
  const Vec3 dir(uy / k, -ux / k, 0.0);
  return Vec3(0, 0, s0) + dir * (1.0 - std::cos(k * length)) / k +
         Vec3::UnitZ() * std::sin(k * length) / k;
}

// Tubes 2 and 3 pulled fully behind the front plate: only tube 1 is exposed.
JointVector single_tube_q(const RobotDesign& d, double tip1_m, double alpha1) {
  JointVector q;
  q << tip1_m - d.tubes[0].length_m, -d.tubes[1].length_m - 0.01, -d.tubes[2].length_m - 0.005,
      alpha1, 0.3, -0.2;
  return q;
}

TEST(CtrClosedForm, SingleFullyCurvedTubeIsACircularArcWithFourthOrderError) {
  const RobotDesign d = rucker2010_design();
  const double kappa = d.tubes[0].curvature_per_m;
  const double lc = d.tubes[0].curved_length_m;
  SolverOptions coarse_opt, fine_opt;
  coarse_opt.steps_per_segment = 8;
  fine_opt.steps_per_segment = 64;
  CosseratModel coarse(d, coarse_opt), fine(d, fine_opt);
  for (double alpha : {0.0, 0.7, -2.1, 3.0}) {
    TipState a, b;
    ASSERT_EQ(coarse.solve(single_tube_q(d, lc, alpha), a), Status::Ok);
    ASSERT_EQ(fine.solve(single_tube_q(d, lc, alpha), b), Status::Ok);
    // u_b = kappa (cos alpha, sin alpha): the tube's x axis turned by alpha.
    const Vec3 expected = arc_tip(kappa * std::cos(alpha), kappa * std::sin(alpha), lc, 0.0);
    const double e8 = (a.position_m - expected).norm();
    const double e64 = (b.position_m - expected).norm();
    EXPECT_LT(e8, 5e-6) << "alpha " << alpha;  // 2.2 rad of arc in 8 RK4 steps
    EXPECT_LT(e64, 5e-9) << "alpha " << alpha;
    EXPECT_GT(e8 / e64, 1000.0) << "RK4 is fourth order: 8x the steps, ~4096x less error";
    EXPECT_LT(a.base_torsion_per_m.cwiseAbs().maxCoeff(), 1e-9);  // one tube: no torsion
  }
}

TEST(CtrClosedForm, SingleTubeWithStraightPartIsLineThenArc) {
  const RobotDesign d = rucker2010_design();
  SolverOptions opt;
  opt.steps_per_segment = 32;
  CosseratModel model(d, opt);
  const double kappa = d.tubes[0].curvature_per_m;
  const double lc = d.tubes[0].curved_length_m;
  const double tip1 = 0.16;  // 57 mm straight, then the 103 mm arc
  const double alpha = 1.1;
  TipState tip;
  ASSERT_EQ(model.solve(single_tube_q(d, tip1, alpha), tip), Status::Ok);
  const Vec3 expected = arc_tip(kappa * std::cos(alpha), kappa * std::sin(alpha), lc, tip1 - lc);
  EXPECT_LT((tip.position_m - expected).norm(), 5e-8);
}

TEST(CtrClosedForm, TwoTorsionallyRigidTubesBendWithTheStiffnessWeightedMeanCurvature) {
  RobotDesign d = rucker2010_design();
  for (TubeParams& t : d.tubes) t.shear_modulus_pa *= 1e8;  // torsionally rigid limit
  SolverOptions opt;
  opt.steps_per_segment = 64;
  CosseratModel model(d, opt);
  const double k1 = d.tubes[0].bending_stiffness(), k2 = d.tubes[1].bending_stiffness();
  const double c1 = d.tubes[0].curvature_per_m, c2 = d.tubes[1].curvature_per_m;
  const double exposed = 0.10;  // both tips at 100 mm: both curved over the whole exposed length
  const double alphas[][2] = {{0.0, 0.0}, {0.0, 1.0}, {0.5, -1.5}, {2.0, -2.5}, {-1.0, 2.9}};
  for (const auto& a : alphas) {
    JointVector q;
    q << exposed - d.tubes[0].length_m, exposed - d.tubes[1].length_m, -d.tubes[2].length_m - 0.005,
        a[0], a[1], 0.0;
    TipState tip;
    ASSERT_EQ(model.solve(q, tip), Status::Ok);
    const double ux = (k1 * c1 * std::cos(a[0]) + k2 * c2 * std::cos(a[1])) / (k1 + k2);
    const double uy = (k1 * c1 * std::sin(a[0]) + k2 * c2 * std::sin(a[1])) / (k1 + k2);
    EXPECT_LT((tip.position_m - arc_tip(ux, uy, exposed, 0.0)).norm(), 1e-7)
        << "alpha " << a[0] << ", " << a[1];
  }
}

TEST(CtrClosedForm, FreeSpaceBaseTorsionalMomentsBalance) {
  // Without external load the total moment in every cross-section vanishes, including about the
  // axis: sum_i k_it u_iz = 0 at the base although each tube is twisted.
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  CosseratModel model(d);
  Rng rng(11);
  double max_twist = 0.0;
  for (int k = 0; k < 50; ++k) {
    const JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    TipState tip;
    ASSERT_EQ(model.solve(q, tip), Status::Ok);
    double total = 0.0, scale = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double m =
          d.tubes[static_cast<std::size_t>(i)].torsional_stiffness() * tip.base_torsion_per_m[i];
      total += m;
      scale += std::abs(m);
    }
    EXPECT_LT(std::abs(total), 1e-9 * std::max(scale, 1e-6));
    max_twist = std::max(max_twist, tip.base_torsion_per_m.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(max_twist, 1.0);  // the samples do exercise torsion
}

TEST(CtrClosedForm, RotatingAllTubesTogetherRotatesTheShapeRigidly) {
  const RobotDesign d = rucker2010_design();
  CosseratModel model(d);
  const JointLimits lim;
  Rng rng(5);
  for (int k = 0; k < 10; ++k) {
    JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    q.tail<3>() *= 0.5;
    TipState a, b;
    ASSERT_EQ(model.solve(q, a), Status::Ok);
    const double turn = 0.4;
    q.tail<3>().array() += turn;
    ASSERT_EQ(model.solve(q, b), Status::Ok);
    const Vec3 rotated = Eigen::AngleAxisd(turn, Vec3::UnitZ()) * a.position_m;
    EXPECT_LT((b.position_m - rotated).norm(), 1e-9);
  }
}

TEST(CtrClosedForm, DiscretisationErrorOfTheDefaultStepCount) {
  // The default 8 RK4 steps per segment against 64: the tip differs by far less than the EM
  // tracker's 0.48 mm RMS noise over the workspace (both models follow a coarse version of the
  // workspace trajectory, so they stay on the same equilibrium branch).
  const RobotDesign d = rucker2010_design();
  SolverOptions fine;
  fine.steps_per_segment = 64;
  CosseratModel coarse_model(d), fine_model(d, fine);
  constexpr int kPoints = 120;
  JointVector traj[kPoints];
  workspace_trajectory(d, JointLimits{}, traj, kPoints);
  double worst = 0.0;
  for (const JointVector& q : traj) {
    TipState a, b;
    ASSERT_EQ(coarse_model.solve(q, a), Status::Ok);
    ASSERT_EQ(fine_model.solve(q, b), Status::Ok);
    worst = std::max(worst, (a.position_m - b.position_m).norm());
  }
  EXPECT_LT(worst, 20e-6);
  EXPECT_GT(worst, 1e-9);  // the comparison is not vacuous
}

}  // namespace
