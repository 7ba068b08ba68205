// The dual-number Jacobians against central finite differences: the shooting Jacobians Newton
// uses (free space and loaded) and the tip Jacobian d p / d q (implicit-function theorem).
#include <gtest/gtest.h>

#include "ctr_test_util.hpp"
#include "ogpoe/ctr/cosserat.hpp"

namespace {

using namespace ogpoe::ctr;
using ogpoe::Status;

TEST(CtrJacobian, TorsionShootingJacobianMatchesFiniteDifferences) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  const CosseratModel model(d);
  Rng rng(21);
  for (int k = 0; k < 20; ++k) {
    const JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    const Vec3 uz0(4.0 * rng.uniform() - 2.0, 4.0 * rng.uniform() - 2.0, rng.uniform() - 0.5);
    Vec3 r;
    Eigen::Matrix3d jac;
    model.torsion_residual(q, uz0, r, jac);
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-6;
      Vec3 rp, rm;
      Eigen::Matrix3d unused;
      Vec3 up = uz0, um = uz0;
      up[j] += h;
      um[j] -= h;
      model.torsion_residual(q, up, rp, unused);
      model.torsion_residual(q, um, rm, unused);
      const Vec3 fd = (rp - rm) / (2.0 * h);
      EXPECT_LT((jac.col(j) - fd).norm(), 1e-6 * (1.0 + fd.norm())) << "sample " << k;
    }
  }
}

TEST(CtrJacobian, LoadedShootingJacobianMatchesFiniteDifferences) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  const CosseratModel model(d);
  Rng rng(22);
  for (int k = 0; k < 10; ++k) {
    const JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    const Vec3 f(0.3 * rng.uniform() - 0.15, 0.3 * rng.uniform() - 0.15, 0.1 * rng.uniform());
    Eigen::Matrix<double, 5, 1> y;
    y << rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5, 0.01 * rng.uniform(),
        -0.01 * rng.uniform();
    Eigen::Matrix<double, 5, 1> r, rp, rm;
    Eigen::Matrix<double, 5, 5> jac, unused;
    model.loaded_residual(q, f, y, r, jac);
    for (int j = 0; j < 5; ++j) {
      const double h = j < 3 ? 1e-6 : 1e-8;  // torsion in 1/m, moments in N m
      Eigen::Matrix<double, 5, 1> yp = y, ym = y;
      yp[j] += h;
      ym[j] -= h;
      model.loaded_residual(q, f, yp, rp, unused);
      model.loaded_residual(q, f, ym, rm, unused);
      const Eigen::Matrix<double, 5, 1> fd = (rp - rm) / (2.0 * h);
      EXPECT_LT((jac.col(j) - fd).norm(), 2e-6 * (1.0 + fd.norm()))
          << "sample " << k << " col " << j;
    }
  }
}

TEST(CtrJacobian, TipJacobianMatchesFiniteDifferencesOfTheSolvedTip) {
  const RobotDesign d = rucker2010_design();
  const JointLimits lim;
  CosseratModel model(d), probe(d);
  Rng rng(23);
  for (int k = 0; k < 15; ++k) {
    JointVector q = ogpoe::ctr::test::random_configuration(d, lim, rng);
    Eigen::Matrix<double, 3, 6> jac;
    ASSERT_EQ(model.tip_jacobian(q, jac), Status::Ok);
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-6;
      JointVector qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      TipState a, b;
      probe.reset_guess();
      ASSERT_EQ(probe.solve(q, a), Status::Ok);  // same branch as q for both probes
      ASSERT_EQ(probe.solve(qp, a), Status::Ok);
      ASSERT_EQ(probe.solve(qm, b), Status::Ok);
      const Vec3 fd = (a.position_m - b.position_m) / (2.0 * h);
      // Translations move the tip ~1 m/m, rotations ~0.05 m/rad.
      EXPECT_LT((jac.col(j) - fd).norm(), 1e-6 + 1e-5 * fd.norm())
          << "sample " << k << " col " << j;
    }
  }
}

}  // namespace
