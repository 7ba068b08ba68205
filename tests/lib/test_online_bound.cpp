// The online free energy (Bui et al. 2017) against the exact GP and against its own
// batch/multi-output special cases (its gradient: test_online_bound_gradient.cpp). Every test
// runs at a shape lib/ precompiles (ogpoe::shapes): the production code, compiled once.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "ogpoe/shapes/21x50x1x200.hpp"
#include "ogpoe/shapes/21x50x7x200.hpp"
#include "ogpoe/shapes/2x20x1x200.hpp"
#include "ogpoe/shapes/6x25x3x200.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"
#include "online_bound_fixtures.hpp"

namespace {

using ogpoe::GpHyperparameters;
using ogpoe::OnlineBound;
using ogpoe::SparseGpExpert;
using namespace ogpoe::test;

TEST(OnlineBound, TitsiasBoundNeverExceedsExactLogMarginal) {
  constexpr int D = 2, M = 20, N = 40;
  static OnlineBound<D, M, 1, 200> bound;
  for (unsigned seed = 0; seed < 40; ++seed) {
    std::mt19937 rng(seed);
    const auto X = random_normal<Eigen::Matrix<double, D, N>>(rng);
    const auto Y = random_normal<Eigen::Matrix<double, 1, N>>(rng);
    const auto Z = random_normal<Eigen::Matrix<double, D, M>>(rng);
    const auto h = random_hyper<D>(rng);
    ASSERT_EQ(bound.set_batch(X.data(), Y.data(), N), ogpoe::Status::Ok);
    bound.clear_old_posterior();
    double F = 0.0;
    ASSERT_TRUE(bound.evaluate(h, Z, 1e-10, F, nullptr));
    const ExactGp exact(h, Eigen::MatrixXd(X), Eigen::VectorXd(Y.transpose()));
    EXPECT_LE(F, exact.log_marginal(h) + 1e-9) << "seed " << seed;
  }
}

TEST(OnlineBound, InducingAtTheDataEqualsTheExactGp) {
  constexpr int D = 2, N = 20;  // M = N: Z = X
  static OnlineBound<D, N, 1, 200> bound;
  for (unsigned seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(seed);
    const Eigen::Matrix<double, D, N> X = random_normal<Eigen::Matrix<double, D, N>>(rng, 2.0);
    const auto Y = random_normal<Eigen::Matrix<double, 1, N>>(rng);
    GpHyperparameters<D> h;
    h.kernel.log_sf2 = 0.3;
    h.kernel.log_ell.setConstant(std::log(0.8));
    h.log_sn2 = std::log(0.05);
    ASSERT_EQ(bound.set_batch(X.data(), Y.data(), N), ogpoe::Status::Ok);
    bound.clear_old_posterior();
    double F = 0.0;
    ASSERT_TRUE(bound.evaluate(h, X, 0.0, F, nullptr));
    SparseGpExpert<D, N, 1> expert;
    install(expert, bound, h, X);
    const ExactGp exact(h, Eigen::MatrixXd(X), Eigen::VectorXd(Y.transpose()));
    EXPECT_NEAR(F, exact.log_marginal(h), 1e-8);  // Z = X: the trace term vanishes
    for (int t = 0; t < 10; ++t) {
      const Eigen::Matrix<double, D, 1> x = random_normal<Eigen::Matrix<double, D, 1>>(rng, 2.0);
      double mean = 0.0, var = 0.0;
      exact.predict(h, x, mean, var);
      const auto p = expert.predict(x);
      EXPECT_NEAR(p.mean(0), mean, 1e-8) << "seed " << seed;
      EXPECT_NEAR(p.latent_variance, var, 1e-8) << "seed " << seed;
    }
  }
}

// With Z and theta frozen, B online updates reproduce one Titsias fit on all the data.
TEST(OnlineBound, StreamingWithFrozenZAndThetaEqualsOneBatchFit) {
  constexpr int D = 6, M = 25, R = 3, B = 5, NB = 10;
  static OnlineBound<D, M, R, 200> stream;
  static OnlineBound<D, M, R, 200> batch;
  for (unsigned seed = 0; seed < 10; ++seed) {
    std::mt19937 rng(seed);
    const auto X = random_normal<Eigen::Matrix<double, D, NB * B>>(rng, 1.5);
    const auto Y = random_normal<Eigen::Matrix<double, R, NB * B>>(rng);
    const Eigen::Matrix<double, D, M> Z = random_normal<Eigen::Matrix<double, D, M>>(rng, 1.5);
    const auto h = random_hyper<D>(rng);
    SparseGpExpert<D, M, R> online;
    double F_sum = 0.0;
    for (int b = 0; b < B; ++b) {
      ASSERT_EQ(stream.set_batch(X.col(b * NB).data(), Y.col(b * NB).data(), NB),
                ogpoe::Status::Ok);
      if (online.has_posterior) {
        stream.set_old_posterior(online.Z, online.P, online.H, online.const_term);
      } else {
        stream.clear_old_posterior();
      }
      double F = 0.0;
      ASSERT_TRUE(stream.evaluate(h, Z, 0.0, F, nullptr));
      F_sum += F;
      install(online, stream, h, Z);
    }
    ASSERT_EQ(batch.set_batch(X.data(), Y.data(), NB * B), ogpoe::Status::Ok);
    batch.clear_old_posterior();
    double F_all = 0.0;
    ASSERT_TRUE(batch.evaluate(h, Z, 0.0, F_all, nullptr));
    SparseGpExpert<D, M, R> offline;
    install(offline, batch, h, Z);
    EXPECT_NEAR(F_sum, F_all, 1e-7 * std::fabs(F_all)) << "seed " << seed;
    for (int t = 0; t < 10; ++t) {
      const Eigen::Matrix<double, D, 1> x = random_normal<Eigen::Matrix<double, D, 1>>(rng, 1.5);
      const auto a = online.predict(x);
      const auto c = offline.predict(x);
      EXPECT_NEAR((a.mean - c.mean).cwiseAbs().maxCoeff(), 0.0, 1e-8) << "seed " << seed;
      EXPECT_NEAR(a.latent_variance, c.latent_variance, 1e-8) << "seed " << seed;
    }
  }
}

// R = 7 outputs (the SARCOS torques) sharing theta and Z: bound, gradient and posterior are
// those of seven single-output experts.
TEST(OnlineBound, SevenOutputsEqualSevenSingleOutputExperts) {
  constexpr int D = 21, M = 50, N = 60, R = 7;
  static OnlineBound<D, M, R, 200> multi;
  static OnlineBound<D, M, 1, 200> single;
  for (unsigned seed = 0; seed < 4; ++seed) {
    std::mt19937 rng(seed);
    // Inputs at a tenth of the lengthscales' scale: in 21 dimensions unit-normal points would be
    // ~6 lengthscales apart and the kernel almost diagonal.
    const auto X = random_normal<Eigen::Matrix<double, D, N>>(rng, 0.15);
    const Eigen::Matrix<double, R, N> Y = random_normal<Eigen::Matrix<double, R, N>>(rng);
    const auto Z = random_normal<Eigen::Matrix<double, D, M>>(rng, 0.15);
    const auto h = random_hyper<D>(rng);
    ASSERT_EQ(multi.set_batch(X.data(), Y.data(), N), ogpoe::Status::Ok);
    multi.clear_old_posterior();
    double F3 = 0.0;
    OnlineBound<D, M, R, 200>::Gradient g3;
    ASSERT_TRUE(multi.evaluate(h, Z, 1e-6, F3, &g3));
    SparseGpExpert<D, M, R> e3;
    install(e3, multi, h, Z);
    double F_sum = 0.0, g_sf2 = 0.0, g_sn2 = 0.0;
    Eigen::Matrix<double, D, M> gZ = Eigen::Matrix<double, D, M>::Zero();
    SparseGpExpert<D, M, 1> e1[R];
    for (int r = 0; r < R; ++r) {
      const Eigen::Matrix<double, 1, N> y = Y.row(r);
      ASSERT_EQ(single.set_batch(X.data(), y.data(), N), ogpoe::Status::Ok);
      single.clear_old_posterior();
      double F = 0.0;
      OnlineBound<D, M, 1, 200>::Gradient g;
      ASSERT_TRUE(single.evaluate(h, Z, 1e-6, F, &g));
      install(e1[r], single, h, Z);
      F_sum += F;
      g_sf2 += g.log_sf2;
      g_sn2 += g.log_sn2;
      gZ += g.Z;
    }
    EXPECT_NEAR(F3, F_sum, 1e-9 * std::fabs(F_sum));
    EXPECT_NEAR(g3.log_sf2, g_sf2, 1e-8 * (1 + std::fabs(g_sf2)));
    EXPECT_NEAR(g3.log_sn2, g_sn2, 1e-8 * (1 + std::fabs(g_sn2)));
    EXPECT_LT((g3.Z - gZ).cwiseAbs().maxCoeff(), 1e-8 * (1 + gZ.cwiseAbs().maxCoeff()));
    const Eigen::Matrix<double, D, 1> x = random_normal<Eigen::Matrix<double, D, 1>>(rng, 0.15);
    const auto p3 = e3.predict(x);
    for (int r = 0; r < R; ++r) {
      const auto p1 = e1[r].predict(x);
      EXPECT_NEAR(p3.mean(r), p1.mean(0), 1e-10);
      EXPECT_NEAR(p3.latent_variance, p1.latent_variance, 1e-12);
    }
  }
}

TEST(OnlineBound, RejectsNonFiniteAndMisSizedBatches) {
  static OnlineBound<2, 20, 1, 200> bound;
  Eigen::Matrix<double, 2, 201> X = Eigen::Matrix<double, 2, 201>::Ones();
  Eigen::Matrix<double, 1, 201> Y = Eigen::Matrix<double, 1, 201>::Ones();
  EXPECT_EQ(bound.set_batch(X.data(), Y.data(), 0), ogpoe::Status::InvalidArgument);
  EXPECT_EQ(bound.set_batch(X.data(), Y.data(), 201), ogpoe::Status::InvalidArgument);
  X(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(bound.set_batch(X.data(), Y.data(), 4), ogpoe::Status::NonFiniteInput);
  X(1, 2) = 0.0;
  Y(0, 3) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(bound.set_batch(X.data(), Y.data(), 4), ogpoe::Status::NonFiniteInput);
}

}  // namespace
