// The online update of one expert: fit quality, robustness on an ordered stream, rollback on bad
// input, and no heap use at the paper's SARCOS shape.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "alloc_counter.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/shapes/21x50x1x200.hpp"
#include "ogpoe/sparse_gp/expert_trainer.hpp"
#include "ogpoe/sparse_gp/predictor.hpp"
#include "ogpoe/toy/sinc.hpp"
#include "toy_exact_capacity.hpp"

namespace {

// The toy's shape as lib/ precompiles it (capacity 200; the tests' batches are smaller).
constexpr int kM = 10;
constexpr int kBatch = 20;
constexpr int kCapacity = 200;
using Expert = ogpoe::SparseGpExpert<1, kM, 1>;
using Trainer = ogpoe::ExpertTrainer<1, kM, 1, kCapacity>;

// Sinc toy options: x scaled by the stream's global standard deviation, lambda = 0.5 (scaled).
ogpoe::ExpertFitOptions toy_options() {
  ogpoe::ExpertFitOptions o;
  o.lengthscale_upper = 2.0 * 0.5;
  o.signal_variance_lower = 0.05;
  return o;
}

double rmse_against_truth(const Expert& e, const ogpoe::toy::SincStream& s, double scale, double lo,
                          double hi) {
  double se = 0.0;
  int count = 0;
  for (int i = 0; i < ogpoe::toy::SincStream::kTest; ++i) {
    const double x = s.x_test[static_cast<std::size_t>(i)];
    if (x < lo || x > hi) continue;
    Eigen::Matrix<double, 1, 1> xs;
    xs(0) = x / scale;
    const double err = e.predict(xs).mean(0) - s.y_test[static_cast<std::size_t>(i)];
    se += err * err;
    ++count;
  }
  return std::sqrt(se / count);
}

// The collapse measured on public OSGPR (sf2 -> 1e-9, l -> hundreds, noise absorbs the signal)
// must not happen: one expert streams the whole sorted sinc toy, learning every hyperparameter.
TEST(ExpertTrainer, SortedSincStreamDoesNotCollapse) {
  static Trainer trainer;
  constexpr double kScale = 2.3;
  for (unsigned seed = 0; seed < 18; ++seed) {
    const ogpoe::toy::SincStream s(seed);
    Expert e;
    e.hyper.kernel.log_sf2 = 0.0;
    e.hyper.kernel.log_ell(0) = std::log(0.5);
    e.hyper.log_sn2 = std::log(0.1);
    for (int b = 0; b < ogpoe::toy::SincStream::kTrain / kBatch; ++b) {
      double X[kBatch], Y[kBatch];
      for (int i = 0; i < kBatch; ++i) {
        X[i] = s.x[static_cast<std::size_t>(b * kBatch + i)] / kScale;
        Y[i] = s.y[static_cast<std::size_t>(b * kBatch + i)];
      }
      ogpoe::ExpertUpdateReport rep;
      ASSERT_EQ(trainer.update(e, X, Y, kBatch, toy_options(), &rep), ogpoe::Status::Ok)
          << "seed " << seed << " batch " << b;
    }
    EXPECT_GT(e.hyper.kernel.signal_variance(), 0.05 * 0.999) << "seed " << seed;
    EXPECT_LT(e.hyper.noise_variance(), 0.2) << "seed " << seed;
    // One M = 10 expert cannot hold all of [-4, 4]; the test is that it still models its most
    // recent region instead of predicting zero everywhere.
    EXPECT_LT(rmse_against_truth(e, s, kScale, 2.0, 4.0), 0.1) << "seed " << seed;
  }
}

TEST(ExpertTrainer, FirstBatchFitsTheSincWithinNoise) {
  static Trainer trainer;
  const ogpoe::toy::SincStream s(3);
  Expert e;
  e.hyper.kernel.log_ell(0) = std::log(0.5);
  e.hyper.log_sn2 = std::log(0.1);
  // Every fifth sample: 100 points spread over the whole range.
  double X[100], Y[100];
  for (int i = 0; i < 100; ++i) {
    X[i] = s.x[static_cast<std::size_t>(5 * i)] / 2.3;
    Y[i] = s.y[static_cast<std::size_t>(5 * i)];
  }
  ogpoe::ExpertUpdateReport rep;
  ASSERT_EQ(trainer.update(e, X, Y, 100, toy_options(), &rep), ogpoe::Status::Ok);
  EXPECT_GT(rep.evaluations, 1);
  double se = 0.0;
  for (int i = 0; i < 100; ++i) {
    Eigen::Matrix<double, 1, 1> x;
    x(0) = X[i];
    const double err = e.predict(x).mean(0) - ogpoe::toy::sinc(X[i] * 2.3);
    se += err * err;
  }
  EXPECT_LT(std::sqrt(se / 100), 0.08);
  EXPECT_NEAR(e.hyper.noise_variance(), 0.04, 0.025);  // the generating noise variance
}

// A batch of n samples costs in proportion to n inside a bound sized for MaxBatch: the bound and
// its gradient must equal those of a bound whose capacity is exactly n (no padding enters), to
// rounding; and whole trainers agree to within what 60 capped L-BFGS-B iterations amplify that
// rounding into (measured: 8e-6 on aarch64, where the products' summation order differs).
TEST(ExpertTrainer, SmallBatchInALargeCapacityEqualsAnExactCapacityTrainer) {
  const ogpoe::toy::SincStream s(5);
  double X[20], Y[20];
  for (int i = 0; i < 20; ++i) {
    X[i] = s.x[static_cast<std::size_t>(7 * i)] / 2.3;
    Y[i] = s.y[static_cast<std::size_t>(7 * i)];
  }
  {
    static ogpoe::OnlineBound<1, kM, 1, kCapacity> big_bound;
    static ogpoe::OnlineBound<1, kM, 1, 20> exact_bound;
    ASSERT_EQ(big_bound.set_batch(X, Y, 20), ogpoe::Status::Ok);
    ASSERT_EQ(exact_bound.set_batch(X, Y, 20), ogpoe::Status::Ok);
    ogpoe::GpHyperparameters<1> h;
    h.kernel.log_ell(0) = std::log(0.4);
    h.log_sn2 = std::log(0.05);
    Eigen::Matrix<double, 1, kM> Z;
    for (int j = 0; j < kM; ++j) Z(0, j) = -1.5 + 0.3 * j;
    double F_big = 0.0, F_exact = 0.0;
    ogpoe::OnlineBound<1, kM, 1, kCapacity>::Gradient g_big;
    ogpoe::OnlineBound<1, kM, 1, 20>::Gradient g_exact;
    ASSERT_TRUE(big_bound.evaluate(h, Z, 1e-6, F_big, &g_big));
    ASSERT_TRUE(exact_bound.evaluate(h, Z, 1e-6, F_exact, &g_exact));
    EXPECT_NEAR(F_big, F_exact, 1e-10 * std::fabs(F_exact));
    EXPECT_NEAR(g_big.log_sf2, g_exact.log_sf2, 1e-8 * (1.0 + std::fabs(g_exact.log_sf2)));
    EXPECT_NEAR(g_big.log_sn2, g_exact.log_sn2, 1e-8 * (1.0 + std::fabs(g_exact.log_sn2)));
    EXPECT_NEAR(g_big.log_ell(0), g_exact.log_ell(0), 1e-8 * (1.0 + std::fabs(g_exact.log_ell(0))));
    EXPECT_LT((g_big.Z - g_exact.Z).cwiseAbs().maxCoeff(),
              1e-8 * (1.0 + g_exact.Z.cwiseAbs().maxCoeff()));
  }
  static Trainer big;
  static ogpoe::ExpertTrainer<1, kM, 1, 20> exact;  // compiled in tests/support (not shipped)
  Expert a, b;
  a.hyper.kernel.log_ell(0) = b.hyper.kernel.log_ell(0) = std::log(0.5);
  a.hyper.log_sn2 = b.hyper.log_sn2 = std::log(0.1);
  for (int batch = 0; batch < 3; ++batch) {
    for (int i = 0; i < 20; ++i) {
      X[i] = s.x[static_cast<std::size_t>(7 * (20 * batch + i))] / 2.3;
      Y[i] = s.y[static_cast<std::size_t>(7 * (20 * batch + i))];
    }
    ASSERT_EQ(big.update(a, X, Y, 20, toy_options()), ogpoe::Status::Ok);
    ASSERT_EQ(exact.update(b, X, Y, 20, toy_options()), ogpoe::Status::Ok);
  }
  for (int i = 0; i < 50; ++i) {
    Eigen::Matrix<double, 1, 1> x;
    x(0) = -1.7 + 0.07 * i;
    const auto pa = a.predict(x), pb = b.predict(x);
    EXPECT_NEAR(pa.mean(0), pb.mean(0), 1e-4);
    EXPECT_NEAR(pa.latent_variance, pb.latent_variance, 1e-4);
  }
}

// One expert (M = 10) after one update on 100 samples of the sinc toy (seed 9).
bool train_sinc_expert(Expert& e) {
  static Trainer trainer;
  const ogpoe::toy::SincStream s(9);
  e.hyper.kernel.log_ell(0) = std::log(0.5);
  e.hyper.log_sn2 = std::log(0.1);
  double X[100], Y[100];
  for (int i = 0; i < 100; ++i) {
    X[i] = s.x[static_cast<std::size_t>(5 * i)] / 2.3;
    Y[i] = s.y[static_cast<std::size_t>(5 * i)];
  }
  return trainer.update(e, X, Y, 100, toy_options()) == ogpoe::Status::Ok;
}

// The snapshot predictor (cached sf2, sn2) gives the expert's own prediction.
TEST(ExpertTrainer, SnapshotPredictorEqualsTheExpertsPrediction) {
  Expert e;
  ASSERT_TRUE(train_sinc_expert(e));
  ogpoe::GpPredictor<1, kM, 1> p;
  p.load(e);
  for (int i = 0; i < 40; ++i) {
    Eigen::Matrix<double, 1, 1> x;
    x(0) = -2.0 + 0.1 * i;
    const auto a = e.predict(x), b = p.predict(x);
    // Same arithmetic; only the storage (Matrix vs Map) differs, which may change the order of a
    // vectorised reduction on some targets: agreement to rounding.
    EXPECT_NEAR(a.mean(0), b.mean(0), 1e-12);
    EXPECT_NEAR(a.latent_variance, b.latent_variance, 1e-12);
    EXPECT_DOUBLE_EQ(a.prior_variance, b.prior_variance);
    EXPECT_DOUBLE_EQ(a.noise_variance, b.noise_variance);
  }
}

// Far from every inducing point the prediction is the prior (mean 0, V = sf2) to rounding, and
// no intermediate is subnormal (the kernel floor): a far query costs what a near one does.
TEST(ExpertTrainer, FarQueryPredictsThePriorWithoutSubnormals) {
  Expert e;
  ASSERT_TRUE(train_sinc_expert(e));
  ogpoe::GpPredictor<1, kM, 1> p;
  p.load(e);
  for (double far : {40.0, 1e3, -1e6}) {
    Eigen::Matrix<double, 1, 1> x;
    x(0) = far;
    const auto g = p.predict(x);
    const double sf2 = std::exp(e.hyper.kernel.log_sf2);
    EXPECT_LT(std::fabs(g.mean(0)), 1e-60) << far;
    EXPECT_NEAR(g.latent_variance, sf2, 1e-12 * sf2) << far;
    EXPECT_EQ(std::fpclassify(g.latent_variance), FP_NORMAL);
    EXPECT_NE(std::fpclassify(g.mean(0)), FP_SUBNORMAL) << far;
  }
}

template <class E>
bool same_state(const E& a, const E& b) {
  return a.Z == b.Z && a.P == b.P && a.H == b.H && a.alpha == b.alpha && a.Cvar == b.Cvar &&
         a.const_term == b.const_term && a.hyper.log_sn2 == b.hyper.log_sn2 &&
         a.hyper.kernel.log_sf2 == b.hyper.kernel.log_sf2 &&
         a.hyper.kernel.log_ell == b.hyper.kernel.log_ell && a.samples_seen == b.samples_seen;
}

// Forgetting (ExpertFitOptions::forgetting): after the map changes (a step of +1 in y, like a
// load), an expert with forgetting follows the new map; without it the old data keep pulling the
// posterior back (its pseudo-likelihood never weakens).
TEST(ExpertTrainer, ForgettingFollowsAChangedMap) {
  static Trainer trainer;
  auto run = [&](double forgetting) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::normal_distribution<double> noise(0.0, 0.05);
    Expert e;
    e.hyper.kernel.log_ell(0) = std::log(0.5);
    e.hyper.log_sn2 = std::log(0.01);
    ogpoe::ExpertFitOptions o;
    o.lengthscale_upper = 2.0;
    o.forgetting = forgetting;
    double X[kBatch], Y[kBatch];
    for (int b = 0; b < 20; ++b) {
      const double shift = b < 10 ? 0.0 : 1.0;
      for (int i = 0; i < kBatch; ++i) {
        X[i] = u(rng);
        Y[i] = std::sin(3.0 * X[i]) + shift + noise(rng);
      }
      EXPECT_EQ(trainer.update(e, X, Y, kBatch, o), ogpoe::Status::Ok) << b;
    }
    double se = 0.0;
    for (int i = 0; i < 41; ++i) {
      Eigen::Matrix<double, 1, 1> x;
      x(0) = -0.9 + 0.045 * i;
      const double err = e.predict(x).mean(0) - (std::sin(3.0 * x(0)) + 1.0);
      se += err * err;
    }
    return std::sqrt(se / 41);
  };
  const double none = run(1.0), forgetting = run(0.9);
  EXPECT_GT(none, 0.2);  // the unforgetting expert is still pulled towards the old map
  EXPECT_LT(forgetting, 0.1);
  EXPECT_LT(forgetting, 0.3 * none);
}

TEST(ExpertTrainer, ForgettingOutsideZeroOneIsRejectedAndChangesNothing) {
  static Trainer trainer;
  Expert e;
  double X[kBatch], Y[kBatch];
  for (int i = 0; i < kBatch; ++i) {
    X[i] = -1.0 + 0.1 * i;
    Y[i] = std::sin(X[i]);
  }
  ASSERT_EQ(trainer.update(e, X, Y, kBatch, toy_options()), ogpoe::Status::Ok);
  const Expert before = e;
  for (double bad : {0.0, -0.5, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    ogpoe::ExpertFitOptions o = toy_options();
    o.forgetting = bad;
    EXPECT_EQ(trainer.update(e, X, Y, kBatch, o), ogpoe::Status::InvalidArgument) << bad;
    EXPECT_TRUE(same_state(e, before)) << bad;
  }
}

TEST(ExpertTrainer, BadBatchLeavesTheExpertUntouched) {
  static Trainer trainer;
  const ogpoe::toy::SincStream s(1);
  Expert e;
  double X[kBatch], Y[kBatch];
  for (int i = 0; i < kBatch; ++i) {
    X[i] = s.x[static_cast<std::size_t>(i)];
    Y[i] = s.y[static_cast<std::size_t>(i)];
  }
  ASSERT_EQ(trainer.update(e, X, Y, kBatch, toy_options()), ogpoe::Status::Ok);
  const Expert before = e;
  Y[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(trainer.update(e, X, Y, kBatch, toy_options()), ogpoe::Status::NonFiniteInput);
  EXPECT_TRUE(same_state(e, before));
  Y[7] = 0.0;
  X[3] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(trainer.update(e, X, Y, kBatch, toy_options()), ogpoe::Status::NonFiniteInput);
  EXPECT_TRUE(same_state(e, before));
  EXPECT_EQ(trainer.update(e, X, Y, kCapacity + 1, toy_options()), ogpoe::Status::InvalidArgument);
  EXPECT_TRUE(same_state(e, before));
}

TEST(ExpertTrainer, FrozenInducingAndHyperparametersAreKept) {
  static Trainer trainer;
  const ogpoe::toy::SincStream s(2);
  Expert e;
  for (int j = 0; j < kM; ++j) e.Z(0, j) = -1.5 + 0.3 * j;
  e.hyper.kernel.log_ell(0) = std::log(0.4);
  const Expert start = e;
  double X[kBatch], Y[kBatch];
  for (int i = 0; i < kBatch; ++i) {
    X[i] = s.x[static_cast<std::size_t>(20 * i)] / 2.3;
    Y[i] = s.y[static_cast<std::size_t>(20 * i)];
  }
  ogpoe::ExpertFitOptions o = toy_options();
  o.freeze_inducing = true;
  o.freeze_hyperparameters = true;
  o.keep_initial_inducing = true;  // the user's Z (without it the first update selects one)
  ogpoe::ExpertUpdateReport rep;
  ASSERT_EQ(trainer.update(e, X, Y, kBatch, o, &rep), ogpoe::Status::Ok);
  EXPECT_EQ(rep.evaluations, 0);
  EXPECT_EQ(e.Z, start.Z);
  EXPECT_EQ(e.hyper.kernel.log_ell, start.hyper.kernel.log_ell);
  o.freeze_hyperparameters = false;
  ASSERT_EQ(trainer.update(e, X, Y, kBatch, o, &rep), ogpoe::Status::Ok);
  EXPECT_EQ(e.Z, start.Z);
  EXPECT_NE(e.hyper.kernel.log_ell, start.hyper.kernel.log_ell);
}

TEST(ExpertTrainer, HybridModeLearnsTheResidualOfAMeanFunction) {
  static Trainer trainer;
  const ogpoe::toy::SincStream s(4);
  Expert e;
  e.hyper.kernel.log_ell(0) = std::log(0.5);
  // m(x) = 0.5 sinc(2.3 x) on the scaled input: the GP only has to learn the other half.
  e.mean_function.fn = [](const double* x, double* out, const void*) {
    out[0] = 0.5 * ogpoe::toy::sinc(2.3 * x[0]);
  };
  double X[kBatch], Y[kBatch];
  for (int i = 0; i < kBatch; ++i) {
    X[i] = s.x[static_cast<std::size_t>(25 * i)] / 2.3;
    Y[i] = s.y[static_cast<std::size_t>(25 * i)];
  }
  ASSERT_EQ(trainer.update(e, X, Y, kBatch, toy_options()), ogpoe::Status::Ok);
  // Far from the data the GP reverts to zero, so the prediction reverts to m(x).
  Eigen::Matrix<double, 1, 1> far;
  far(0) = 40.0;
  EXPECT_NEAR(e.predict(far).mean(0), 0.5 * ogpoe::toy::sinc(2.3 * 40.0), 1e-6);
  double se = 0.0;
  for (int i = 0; i < kBatch; ++i) {
    Eigen::Matrix<double, 1, 1> x;
    x(0) = X[i];
    const double err = e.predict(x).mean(0) - ogpoe::toy::sinc(2.3 * X[i]);
    se += err * err;
  }
  EXPECT_LT(std::sqrt(se / kBatch), 0.15);
}

// Two updates (the first fit, then an online update) and 100 predictions at D = 21, M = 50,
// N = 100 with `max_iterations` L-BFGS-B iterations per update make no heap call.
void expect_no_heap_at_sarcos_shape(int max_iterations, unsigned seed) {
  constexpr int D = 21, M = 50, N = 100;
  static ogpoe::ExpertTrainer<D, M, 1, 200> trainer;
  static ogpoe::SparseGpExpert<D, M, 1> e;
  static Eigen::Matrix<double, D, N> X;
  static Eigen::Matrix<double, 1, N> Y;
  e = ogpoe::SparseGpExpert<D, M, 1>{};
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (Eigen::Index i = 0; i < X.size(); ++i) X(i) = nd(rng);
  for (int i = 0; i < N; ++i) Y(i) = std::sin(X(0, i)) + 0.1 * nd(rng);
  e.hyper.kernel.log_ell.setConstant(std::log(3.0));
  ogpoe::ExpertFitOptions o;
  o.max_iterations = max_iterations;
  Eigen::internal::set_is_malloc_allowed(false);
  std::uint64_t allocations = 0;
  ogpoe::Status first, second;
  double sink = 0.0;
  {
    ogpoe::test::AllocationScope scope;
    first = trainer.update(e, X.data(), Y.data(), N, o);
    second = trainer.update(e, X.data(), Y.data(), N, o);
    for (int i = 0; i < 100; ++i) sink += e.predict(X.col(i)).mean(0);
    allocations = scope.count();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(first, ogpoe::Status::Ok);
  EXPECT_EQ(second, ogpoe::Status::Ok);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(allocations, 0u);
}

TEST(ExpertTrainer, NoHeapAtSarcosShape) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  expect_no_heap_at_sarcos_shape(5, 5);
}

// With no L-BFGS-B iteration allowed (max_iterations = 0: the warm-up of `robust+res+it0`, and
// frozen theta after it) the update is the closed form: greedy Z, one bound evaluation, q(u_b)
// from B6-B8. It must equal what the optimiser returns when it may evaluate once but not step
// (max_evaluations = 1), and it must not call the bound with its gradient (no evaluations).
TEST(ExpertTrainer, ClosedFormUpdateEqualsTheOptimiserThatCannotStep) {
  constexpr int D = 21, M = 50, N = 60;
  static ogpoe::ExpertTrainer<D, M, 1, 200> trainer;
  static ogpoe::SparseGpExpert<D, M, 1> closed, stepped;
  static Eigen::Matrix<double, D, 3 * N> X;
  static Eigen::Matrix<double, 1, 3 * N> Y;
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (Eigen::Index i = 0; i < X.size(); ++i) X(i) = nd(rng);
  for (int i = 0; i < 3 * N; ++i) Y(i) = std::sin(X(0, i)) + 0.5 * X(3, i) + 0.1 * nd(rng);
  for (const bool frozen_theta : {false, true}) {
    closed = ogpoe::SparseGpExpert<D, M, 1>{};
    closed.hyper.kernel.log_ell.setConstant(std::log(2.5));
    closed.hyper.log_sn2 = std::log(0.02);
    stepped = closed;
    ogpoe::ExpertFitOptions a;
    a.max_iterations = 0;
    a.freeze_hyperparameters = frozen_theta;
    ogpoe::ExpertFitOptions b = a;
    b.max_iterations = 30;
    b.max_evaluations = 1;
    for (int t = 0; t < 3; ++t) {  // the first update has no old posterior, the later ones do
      ogpoe::ExpertUpdateReport ra, rb;
      ASSERT_EQ(trainer.update(closed, X.col(t * N).data(), Y.col(t * N).data(), N, a, &ra),
                ogpoe::Status::Ok);
      ASSERT_EQ(trainer.update(stepped, X.col(t * N).data(), Y.col(t * N).data(), N, b, &rb),
                ogpoe::Status::Ok);
      EXPECT_EQ(ra.evaluations, 0);
      EXPECT_EQ(rb.evaluations, 1);
      EXPECT_EQ(closed.Z, stepped.Z);
      EXPECT_EQ(closed.hyper.kernel.log_ell, stepped.hyper.kernel.log_ell);
      EXPECT_EQ(closed.hyper.log_sn2, stepped.hyper.log_sn2);
      const double tol = 1e-12;
      EXPECT_LE((closed.P - stepped.P).cwiseAbs().maxCoeff(), tol * (1.0 + stepped.P.norm()));
      EXPECT_LE((closed.H - stepped.H).cwiseAbs().maxCoeff(), tol * (1.0 + stepped.H.norm()));
      EXPECT_LE((closed.alpha - stepped.alpha).cwiseAbs().maxCoeff(),
                tol * (1.0 + stepped.alpha.norm()));
      EXPECT_LE((closed.Cvar - stepped.Cvar).cwiseAbs().maxCoeff(),
                tol * (1.0 + stepped.Cvar.norm()));
      EXPECT_NEAR(closed.const_term, stepped.const_term,
                  tol * (1.0 + std::abs(stepped.const_term)));
      EXPECT_NEAR(ra.free_energy, rb.free_energy, tol * (1.0 + std::abs(rb.free_energy)));
      EXPECT_TRUE(std::isfinite(ra.free_energy));
    }
  }
}

// The closed-form update (max_iterations = 0) at the same shape makes no heap call either.
TEST(ExpertTrainer, NoHeapInTheClosedFormUpdateAtSarcosShape) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  expect_no_heap_at_sarcos_shape(0, 6);
}

}  // namespace
