// The jitter of the online bound (issue 17, docs/results/diffcheck.md), against the math:
// 1. Frozen inducing inputs at the production jitter: with Z and theta fixed, streaming batches
//    through the online bound is one Titsias fit on all of them, at the same jitter. The identity
//    holds only if the old and the new inducing variables are the same (K_ba = K_bb with its
//    jitter); with K_ba = k(Z, Z) each update shrank the old information by (1 - eps/lambda_i)^2
//    per eigen-direction of K_aa (against the reference implementation: predictions 1e-4, free
//    energy 8e-3 relative off on the non-stationary 1-D stream).
// 2. The jitter is a device of the K_bb factorisation: with a well-conditioned K_bb the bound
//    barely depends on it, however ill-conditioned the old K_aa was. A jitter on K_aa in the
//    trace term added -R/2 eps sf2 tr(P_a) to F, O(1) nats when P_a is large.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/sparse_gp/expert_trainer.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"

namespace {

constexpr int kM = 10;
using Expert = ogpoe::SparseGpExpert<1, kM, 1>;
using Trainer = ogpoe::ExpertTrainer<1, kM, 1, 200>;

ogpoe::ExpertFitOptions frozen() {
  ogpoe::ExpertFitOptions o;  // default jitter 1e-6 sf2
  o.freeze_inducing = true;
  o.freeze_hyperparameters = true;
  o.keep_initial_inducing = true;
  return o;
}

Expert start(double ell) {
  Expert e;
  for (int j = 0; j < kM; ++j) e.Z(0, j) = -3.0 + 6.0 * j / (kM - 1);
  e.hyper.kernel.log_sf2 = std::log(0.5);
  e.hyper.kernel.log_ell(0) = std::log(ell);
  e.hyper.log_sn2 = std::log(0.04);
  return e;
}

TEST(FrozenInducing, StreamEqualsOneBatchFitAtTheProductionJitter) {
  static Trainer trainer;
  constexpr int kBatch = 20, kBatches = 8, kN = kBatch * kBatches;
  for (const double ell : {0.5, 1.0, 2.0}) {  // cond(K_zz) from ~1e2 to ~1e7
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(-3.0, 3.0);
    std::normal_distribution<double> noise(0.0, 0.2);
    double X[kN], Y[kN];
    for (int i = 0; i < kN; ++i) {
      X[i] = ux(rng);
      Y[i] = std::sin(2.0 * X[i]) + noise(rng);
    }
    Expert stream = start(ell), batch = start(ell);
    const ogpoe::ExpertFitOptions o = frozen();
    double F_sum = 0.0;
    for (int b = 0; b < kBatches; ++b) {
      ogpoe::ExpertUpdateReport rep;
      ASSERT_EQ(trainer.update(stream, X + b * kBatch, Y + b * kBatch, kBatch, o, &rep),
                ogpoe::Status::Ok);
      F_sum += rep.free_energy;
    }
    ogpoe::ExpertUpdateReport rep;
    ASSERT_EQ(trainer.update(batch, X, Y, kN, o, &rep), ogpoe::Status::Ok);
    EXPECT_NEAR(F_sum, rep.free_energy, 1e-9 * std::fabs(rep.free_energy)) << "ell " << ell;
    double max_rel = 0.0;
    for (int t = 0; t <= 60; ++t) {
      Eigen::Matrix<double, 1, 1> x;
      x(0) = -3.3 + 0.11 * t;
      const auto a = stream.predict(x);
      const auto c = batch.predict(x);
      max_rel =
          std::fmax(max_rel, std::fabs(a.mean(0) - c.mean(0)) / (std::fabs(c.mean(0)) + 1e-3));
      max_rel =
          std::fmax(max_rel, std::fabs(a.latent_variance - c.latent_variance) / c.latent_variance);
    }
    EXPECT_LT(max_rel, 1e-8) << "ell " << ell;
  }
}

TEST(OnlineBoundJitter, WellConditionedKbbMakesTheBoundJitterFree) {
  using Bound = ogpoe::OnlineBound<1, kM, 1, 200>;
  static Bound bound;
  ogpoe::GpHyperparameters<1> h;
  h.kernel.log_sf2 = std::log(0.8);
  h.kernel.log_ell(0) = std::log(0.5);
  h.log_sn2 = std::log(0.01);
  // Old fit: inducing inputs packed into [-0.5, 0.5] (ill-conditioned K_aa: large P_a).
  Eigen::Matrix<double, 1, kM> Za, Zb;
  for (int j = 0; j < kM; ++j) {
    Za(0, j) = -0.5 + 1.0 * j / (kM - 1);
    Zb(0, j) = -3.0 + 6.0 * j / (kM - 1);  // new ones spread out: well-conditioned K_bb
  }
  double X[40], Y[40];
  for (int i = 0; i < 40; ++i) {
    X[i] = -2.0 + 4.0 * i / 39.0;
    Y[i] = std::sin(1.3 * X[i]);
  }
  ASSERT_EQ(bound.set_batch(X, Y, 20), ogpoe::Status::Ok);
  bound.clear_old_posterior();
  double F = 0.0;
  ASSERT_TRUE(bound.evaluate(h, Za, 1e-6, F, nullptr));
  Bound::Posterior old;
  bound.posterior(old);
  // The case that matters: a jitter eps sf2 on K_aa would move F by R/2 eps sf2 tr(P_a) > 1 nat
  // (8.5 nats here: tr P_a = 2.1e7).
  ASSERT_GT(0.5 * 1e-6 * 0.8 * old.P.trace(), 1.0) << "tr P_a = " << old.P.trace();
  ASSERT_EQ(bound.set_batch(X + 20, Y + 20, 20), ogpoe::Status::Ok);
  double F_prod = 0.0, F_tiny = 0.0;
  bound.set_old_posterior(Za, old.P, old.H, old.const_term);
  ASSERT_TRUE(bound.evaluate(h, Zb, 1e-6, F_prod, nullptr));
  bound.set_old_posterior(Za, old.P, old.H, old.const_term);
  ASSERT_TRUE(bound.evaluate(h, Zb, 1e-12, F_tiny, nullptr));
  // Only K_bb's jitter is left, through Psi_a P_a Psi_a' (measured 1.3e-3 nats).
  EXPECT_NEAR(F_prod, F_tiny, 1e-2) << "tr P_a = " << old.P.trace();
}

// The shared-variable path (frozen Z) with theta free: its theta gradient is exact (central
// differences of the same bound; K_ba = K_aa = K_bb carry the jitter eps sf2, which scales with
// sf2).
TEST(OnlineBoundJitter, SharedInducingThetaGradientMatchesCentralDifferences) {
  using Bound = ogpoe::OnlineBound<1, kM, 1, 200>;
  static Bound bound;
  Expert e = start(0.7);
  double X[40], Y[40];
  for (int i = 0; i < 40; ++i) {
    X[i] = -2.5 + 5.0 * i / 39.0;
    Y[i] = std::sin(1.7 * X[i]) + 0.1 * std::cos(7.0 * i);
  }
  ASSERT_EQ(bound.set_batch(X, Y, 20), ogpoe::Status::Ok);
  bound.clear_old_posterior();
  double F = 0.0;
  ASSERT_TRUE(bound.evaluate(e.hyper, e.Z, 1e-6, F, nullptr));
  Bound::Posterior old;
  bound.posterior(old);
  ASSERT_EQ(bound.set_batch(X + 20, Y + 20, 20), ogpoe::Status::Ok);
  bound.set_old_posterior(e.Z, old.P, old.H, old.const_term);
  bound.set_shared_inducing(true);
  ogpoe::GpHyperparameters<1> h = e.hyper;
  h.kernel.log_sf2 = std::log(0.9);  // theta moved away from the old fit's
  h.kernel.log_ell(0) = std::log(0.6);
  h.log_sn2 = std::log(0.03);
  Bound::Gradient g;
  ASSERT_TRUE(bound.evaluate(h, e.Z, 1e-6, F, &g));
  auto at = [&](int k, double d) {
    ogpoe::GpHyperparameters<1> t = h;
    if (k == 0) t.kernel.log_sf2 += d;
    if (k == 1) t.kernel.log_ell(0) += d;
    if (k == 2) t.log_sn2 += d;
    double f = 0.0;
    EXPECT_TRUE(bound.evaluate(t, e.Z, 1e-6, f, nullptr));
    return f;
  };
  const double step = 1e-5;
  const double analytic[3] = {g.log_sf2, g.log_ell(0), g.log_sn2};
  for (int k = 0; k < 3; ++k) {
    const double fd = (at(k, step) - at(k, -step)) / (2.0 * step);
    EXPECT_NEAR(analytic[k], fd, 1e-6 * (1.0 + std::fabs(fd))) << "component " << k;
  }
}

}  // namespace
