// One online update of a cloned expert against the independent reference implementation (issue
// 17, docs/results/diffcheck.md cause 9). On the 1-D non-stationary stream (seed 13) the last
// experts, cloned along a chain of neighbours, raise their noise variance batch after batch. The
// fixture is one such update as ogpoe-stream had it: the old posterior spans the whole clone
// chain's history (Z_a over [-2.85, 2.15]) while the batch lies in [2.23, 2.50]. The tests pin
// that at identical inputs the bound, its gradient and the optimiser agree with the reference
// (PyTorch autograd, SciPy L-BFGS-B) and with finite differences: the noise rise (sn2 0.019 ->
// 0.11 here, the truth 0.04) is the bound's optimum from this start, not a defect of either.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "fixtures/cloned_expert_update.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/sparse_gp/expert_trainer.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"

namespace {

namespace fx = cloned_expert_fixture;
constexpr int kM = fx::kM;
using Bound = ogpoe::OnlineBound<1, kM, 1, 200>;
using Expert = ogpoe::SparseGpExpert<1, kM, 1>;
using Trainer = ogpoe::ExpertTrainer<1, kM, 1, 200>;

ogpoe::GpHyperparameters<1> hyper(const double* t) {
  ogpoe::GpHyperparameters<1> h;
  h.kernel.log_sf2 = t[0];
  h.kernel.log_ell(0) = t[1];
  h.log_sn2 = t[2];
  return h;
}

Expert old_expert() {
  Expert e;
  e.hyper = hyper(fx::theta0);
  for (int j = 0; j < kM; ++j) {
    e.Z(0, j) = fx::Za[j];
    e.H(j, 0) = fx::Ha[j];
    for (int i = 0; i < kM; ++i) e.P(i, j) = fx::Pa[j * kM + i];
  }
  e.const_term = fx::const_a;
  e.has_posterior = true;
  return e;
}

TEST(ClonedExpertUpdate, BoundAndGradientEqualTheReferenceAndFiniteDifferences) {
  static Bound bound;
  const Expert e = old_expert();
  ASSERT_EQ(bound.set_batch(fx::X, fx::Y, fx::kN), ogpoe::Status::Ok);
  bound.set_old_posterior(e.Z, e.P, e.H, e.const_term);
  Eigen::Matrix<double, 1, kM> Z0;
  for (int j = 0; j < kM; ++j) Z0(0, j) = fx::Z0[j];
  double theta[3] = {fx::theta0[0], fx::theta0[1], fx::theta0[2]};
  double F = 0.0;
  Bound::Gradient g;
  ASSERT_TRUE(bound.evaluate(hyper(theta), Z0, 1e-6, F, &g));
  // eq. B5 and G1-G6 against the reference's float64 torch autograd at the same point
  EXPECT_NEAR(F, fx::ref_F0, 1e-10 * std::fabs(fx::ref_F0));
  const double ours[3] = {g.log_sf2, g.log_ell(0), g.log_sn2};
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(ours[k], fx::ref_grad0[k], 1e-9 * std::fmax(1.0, std::fabs(fx::ref_grad0[k])));
  for (int j = 0; j < kM; ++j)
    EXPECT_NEAR(g.Z(0, j), fx::ref_grad0[3 + j],
                1e-9 * std::fmax(1.0, std::fabs(fx::ref_grad0[3 + j])));
  // and against central differences in theta (the old-data terms: K_aa and K_ba under the
  // current theta at the old Z_a, which lies mostly away from the batch)
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-5;
    double tp[3] = {theta[0], theta[1], theta[2]}, tm[3] = {theta[0], theta[1], theta[2]};
    tp[k] += h;
    tm[k] -= h;
    double Fp = 0.0, Fm = 0.0;
    ASSERT_TRUE(bound.evaluate(hyper(tp), Z0, 1e-6, Fp, nullptr));
    ASSERT_TRUE(bound.evaluate(hyper(tm), Z0, 1e-6, Fm, nullptr));
    EXPECT_NEAR((Fp - Fm) / (2.0 * h), ours[k], 1e-5 * std::fmax(1.0, std::fabs(ours[k])));
  }
}

TEST(ClonedExpertUpdate, TrainerReachesWhatSciPyReachesFromTheSameStart) {
  static Trainer trainer;
  Expert e = old_expert();
  ogpoe::ExpertFitOptions o;  // the paper's configuration: 30 iterations, 60 evaluations
  o.lengthscale_upper = 2.0 * fx::kLambda;
  ogpoe::ExpertUpdateReport rep;
  ASSERT_EQ(trainer.update(e, fx::X, fx::Y, fx::kN, o, &rep), ogpoe::Status::Ok);
  // The greedy start is the fixture's Z0, so the two optimisers start from the same point and
  // end at the same point (SciPy: 27 iterations, F -11.5007, sn2 0.110).
  EXPECT_NEAR(rep.free_energy, fx::ref_F_opt, 1e-6 * std::fabs(fx::ref_F_opt));
  EXPECT_NEAR(e.hyper.kernel.log_sf2, fx::ref_theta_opt[0], 1e-3);
  EXPECT_NEAR(e.hyper.kernel.log_ell(0), fx::ref_theta_opt[1], 1e-3);
  EXPECT_NEAR(e.hyper.log_sn2, fx::ref_theta_opt[2], 1e-3);
  // The reference's own random starts end lower on the same bound (-15 to -425 nats, sn2
  // 0.066-0.095): the higher optimum is the one that keeps the noise high.
  for (const double Fr : fx::ref_random_F) EXPECT_GT(rep.free_energy, Fr);
}

}  // namespace
