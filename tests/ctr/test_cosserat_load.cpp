// The loaded model (Rucker's m, n states with a tip point force) and penalty contact.
#include <gtest/gtest.h>

#include "ctr_test_util.hpp"
#include "ogpoe/ctr/cosserat.hpp"

namespace {

using namespace ogpoe::ctr;
using ogpoe::Status;

TEST(CtrLoad, ZeroForceReproducesTheFreeSpaceSolution) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  CosseratModel model(d);
  Rng rng(41);
  for (int k = 0; k < 20; ++k) {
    const JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    TipState free_tip, loaded;
    ASSERT_EQ(model.solve(q, free_tip), Status::Ok);
    ASSERT_EQ(model.solve_loaded(q, Vec3::Zero(), loaded), Status::Ok);
    EXPECT_LT((free_tip.position_m - loaded.position_m).norm(), 1e-10);
    EXPECT_LT(loaded.base_moment_nm.norm(), 1e-12);
  }
}

TEST(CtrLoad, TipDeflectsInTheDirectionOfTheForce) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  CosseratModel model(d);
  Rng rng(42);
  for (int k = 0; k < 15; ++k) {
    const JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    TipState free_tip;
    ASSERT_EQ(model.solve(q, free_tip), Status::Ok);
    const Vec3 tangent = free_tip.rotation.col(2);
    for (const Vec3& dir : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 1, 0).normalized()}) {
      // Lateral to the tip tangent: the compliant direction of the rod.
      const Vec3 lateral = (dir - dir.dot(tangent) * tangent).normalized();
      const Vec3 force = 0.05 * lateral;  // 50 mN
      TipState loaded;
      ASSERT_EQ(model.solve_loaded(q, force, loaded), Status::Ok);
      EXPECT_LT(loaded.residual, 1e-9);
      const Vec3 dp = loaded.position_m - free_tip.position_m;
      EXPECT_GT(dp.norm(), 1e-4);  // 50 mN bends this robot by millimetres
      // Positive work, and mostly along the force (compliance is symmetric positive definite).
      EXPECT_GT(dp.dot(lateral), 0.5 * dp.norm()) << "sample " << k;
    }
  }
}

TEST(CtrLoad, SmallLoadsActLinearlyAndGlobalMomentBalanceHolds) {
  const RobotDesign d = rucker2010_design();
  CosseratModel model(d);
  const JointVector q = rucker2010_home() + (JointVector() << 0, 0, 0, 0.5, -0.3, 0.2).finished();
  TipState free_tip, a, b;
  ASSERT_EQ(model.solve(q, free_tip), Status::Ok);
  const Vec3 f(0.004, -0.003, 0.001);
  ASSERT_EQ(model.solve_loaded(q, f, a), Status::Ok);
  ASSERT_EQ(model.solve_loaded(q, 2.0 * f, b), Status::Ok);
  const Vec3 da = a.position_m - free_tip.position_m, db = b.position_m - free_tip.position_m;
  EXPECT_LT((db - 2.0 * da).norm(), 0.03 * db.norm());
  // Global balance m(0) = p(L) x F (m(L) = 0, m' = F x p'). The bending part of m(L) is a
  // solved residual; its axial part vanishes only up to the RK4 error of the torsion identity
  // sum k_it u_iz = (R^T m)_z (~4e-11 N m here, against |m(0)| ~ 1e-3 N m).
  const Vec3 m0 = b.position_m.cross(2.0 * f);
  EXPECT_NEAR(b.base_moment_nm.x(), m0.x(), 1e-6 * m0.norm());
  EXPECT_NEAR(b.base_moment_nm.y(), m0.y(), 1e-6 * m0.norm());
}

TEST(CtrContact, PenaltyContactFindsTheEquilibriumForce) {
  const RobotDesign d = rucker2010_design();
  CosseratModel model(d);
  const JointVector q = rucker2010_home() + (JointVector() << 0, 0, 0, 0.5, -0.3, 0.2).finished();
  TipState free_tip;
  ASSERT_EQ(model.solve(q, free_tip), Status::Ok);
  // A wall 3 mm inside the free tip, normal along -x: the tip must be pushed back.
  ContactPlane wall;
  wall.normal = -Vec3::UnitX();
  wall.offset_m = -(free_tip.position_m.x() - 3e-3);
  ASSERT_NEAR(wall.penetration_m(free_tip.position_m), 3e-3, 1e-12);
  double last_pen = 1.0;
  for (double k : {500.0, 5000.0, 50000.0}) {
    wall.stiffness_n_per_m = k;
    TipState tip;
    ASSERT_EQ(model.solve_contact(q, wall, tip), Status::Ok);
    ASSERT_TRUE(tip.in_contact);
    const double pen = wall.penetration_m(tip.position_m);
    EXPECT_GT(pen, 0.0);
    EXPECT_LT(pen, 3e-3);
    EXPECT_LT(pen, last_pen);  // stiffer wall, less penetration
    last_pen = pen;
    // The force is along the normal with the penalty magnitude of the final penetration.
    EXPECT_LT((tip.tip_force_n - tip.tip_force_n.dot(wall.normal) * wall.normal).norm(), 1e-12);
    EXPECT_NEAR(tip.tip_force_n.dot(wall.normal), k * pen, 1e-9 * k);
    // Same equilibrium as a known-force solve with that force.
    TipState check;
    ASSERT_EQ(model.solve_loaded(q, tip.tip_force_n, check), Status::Ok);
    EXPECT_LT((check.position_m - tip.position_m).norm(), 1e-9);
  }
  EXPECT_LT(last_pen, 0.1e-3);  // 50 kN/m: the plane is effectively rigid
}

TEST(CtrContact, NoContactWhenTheTipIsOutsideTheObstacle) {
  const RobotDesign d = rucker2010_design();
  CosseratModel model(d);
  const JointVector q = rucker2010_home();
  TipState free_tip, tip;
  ASSERT_EQ(model.solve(q, free_tip), Status::Ok);
  ContactPlane wall;
  wall.normal = -Vec3::UnitX();
  wall.offset_m = -(free_tip.position_m.x() + 1e-3);  // 1 mm beyond the tip
  ASSERT_EQ(model.solve_contact(q, wall, tip), Status::Ok);
  EXPECT_FALSE(tip.in_contact);
  EXPECT_EQ(tip.tip_force_n.norm(), 0.0);
  EXPECT_LT((tip.position_m - free_tip.position_m).norm(), 1e-12);
}

}  // namespace

namespace {

TEST(CtrContact, ContactSolvesConvergeAcrossTheWorkspace) {
  // Random configurations, random plane orientations, 1-12 mm deep into the free tip.
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  CosseratModel model(d);
  Rng rng(5);
  int contacts = 0;
  for (int k = 0; k < 150; ++k) {
    const JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    model.reset_guess();
    TipState free_tip;
    ASSERT_EQ(model.solve(q, free_tip), Status::Ok);
    Vec3 n(rng.normal(), rng.normal(), rng.normal());
    n.normalize();
    ContactPlane wall;
    wall.normal = n;
    wall.offset_m = n.dot(free_tip.position_m) + 1e-3 + 11e-3 * rng.uniform();
    TipState tip;
    ASSERT_EQ(model.solve_contact(q, wall, tip), Status::Ok) << "sample " << k;
    ASSERT_TRUE(tip.in_contact);
    ++contacts;
    const double pen = wall.penetration_m(tip.position_m);
    EXPECT_NEAR(tip.tip_force_n.dot(n), wall.stiffness_n_per_m * pen, 1e-8);
    EXPECT_LT(pen, wall.penetration_m(free_tip.position_m));
  }
  EXPECT_EQ(contacts, 150);
}

}  // namespace

namespace {

TEST(CtrLoad, LoadedSolvesConvergeAcrossTheWorkspace) {
  // Random configurations and force directions up to 0.5 N (tip deflections of centimetres).
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  CosseratModel model(d);
  Rng rng(9);
  for (int k = 0; k < 100; ++k) {
    const JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    Vec3 n(rng.normal(), rng.normal(), rng.normal());
    n.normalize();
    model.reset_guess();
    TipState tip;
    ASSERT_EQ(model.solve_loaded(q, 0.5 * rng.uniform() * n, tip), Status::Ok) << "sample " << k;
    EXPECT_LT(tip.residual, 1e-9);
  }
}

}  // namespace
