// The OGPoE model: DP-means partitioning, expert lifecycle, fusion rules, capacity, rollback,
// serialisation, allocation, and the 1-D toy regression bound.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/shapes/21x50x1x200.hpp"
#include "ogpoe/toy/sinc.hpp"

namespace {

using ogpoe::FusionRule;
using ogpoe::Status;

// --- DP-means -----------------------------------------------------------------------------
TEST(DpMeans, OpensExactlyAboveTheThreshold) {
  ogpoe::DpMeans<1, 4> dp;
  Eigen::Matrix<double, 1, 1> x;
  x(0) = 0.0;
  ASSERT_EQ(dp.open(x), 0);
  double d2 = 0.0;
  x(0) = 0.5;
  EXPECT_EQ(dp.nearest(x, d2), 0);
  EXPECT_FALSE(dp.opens_cluster(d2, 0.5, ogpoe::DpMeansRule::Radius));  // distance == lambda
  x(0) = 0.5 + 1e-12;
  dp.nearest(x, d2);
  EXPECT_TRUE(dp.opens_cluster(d2, 0.5, ogpoe::DpMeansRule::Radius));
  // Kulis & Jordan: the squared distance against lambda.
  x(0) = std::sqrt(0.5);
  dp.nearest(x, d2);
  EXPECT_FALSE(dp.opens_cluster(d2 - 1e-15, 0.5, ogpoe::DpMeansRule::SquaredDistance));
  EXPECT_TRUE(dp.opens_cluster(0.5 + 1e-12, 0.5, ogpoe::DpMeansRule::SquaredDistance));
}

TEST(DpMeans, RunningMeanAndCapacity) {
  ogpoe::DpMeans<2, 2> dp;
  Eigen::Vector2d a(1.0, 2.0);
  ASSERT_EQ(dp.open(a), 0);
  dp.absorb(0, Eigen::Vector2d(2.0, 4.0), 2);  // two samples at (1, 2)
  dp.absorb(0, Eigen::Vector2d(4.0, 0.0), 1);  // one at (4, 0)
  EXPECT_NEAR(dp.mean(0)(0), 2.0, 1e-15);
  EXPECT_NEAR(dp.mean(0)(1), 4.0 / 3.0, 1e-15);
  EXPECT_EQ(dp.samples(0), 3);
  EXPECT_EQ(dp.open(a), 1);
  EXPECT_EQ(dp.open(a), -1);  // full
}

// --- Fusion -------------------------------------------------------------------------------
TEST(Fusion, MatchesHandComputedValues) {
  ogpoe::ExpertOpinion<1> ops[2];
  ops[0].mean << 1.0;
  ops[0].latent_variance = 0.1;
  ops[0].prior_variance = 1.0;
  ops[0].noise_variance = 0.01;
  ops[0].squared_distance = 0.04;
  ops[1].mean << 3.0;
  ops[1].latent_variance = 0.5;
  ops[1].prior_variance = 1.0;
  ops[1].noise_variance = 0.03;
  ops[1].squared_distance = 1.0;
  // gPoE: beta = 0.5 log(1/0.1), 0.5 log(1/0.5), normalised.
  const double b0r = 0.5 * std::log(10.0), b1r = 0.5 * std::log(2.0);
  const double b0 = b0r / (b0r + b1r), b1 = b1r / (b0r + b1r);
  const double prec = b0 / 0.1 + b1 / 0.5;
  auto g = ogpoe::fuse(ops, 2, FusionRule::GPoE, 0.5);
  EXPECT_NEAR(g.latent_variance, 1.0 / prec, 1e-14);
  EXPECT_NEAR(g.mean(0), (b0 / 0.1 * 1.0 + b1 / 0.5 * 3.0) / prec, 1e-14);
  EXPECT_NEAR(g.noise_variance, b0 * 0.01 + b1 * 0.03, 1e-15);
  // PoE: plain precision sum.
  auto p = ogpoe::fuse(ops, 2, FusionRule::PoE, 0.5);
  EXPECT_NEAR(p.latent_variance, 1.0 / 12.0, 1e-14);
  EXPECT_NEAR(p.mean(0), (10.0 + 6.0) / 12.0, 1e-14);
  // BCM with equal priors: sum V_i^-1 + (1 - K) / s.
  auto b = ogpoe::fuse(ops, 2, FusionRule::BCM, 0.5);
  EXPECT_NEAR(b.latent_variance, 1.0 / (12.0 - 1.0), 1e-14);
  EXPECT_NEAR(b.mean(0), 16.0 / 11.0, 1e-14);
  // rBCM: sum beta_i V_i^-1 + (1 - sum beta_i) / s, unnormalised betas.
  auto r = ogpoe::fuse(ops, 2, FusionRule::RBCM, 0.5);
  const double rprec = b0r * 10.0 + b1r * 2.0 + (1.0 - b0r - b1r);
  EXPECT_NEAR(r.latent_variance, 1.0 / rprec, 1e-14);
  EXPECT_NEAR(r.mean(0), (b0r * 10.0 + b1r * 6.0) / rprec, 1e-14);
  // NLE: the nearest cluster.
  auto n = ogpoe::fuse(ops, 2, FusionRule::NLE, 0.5);
  EXPECT_EQ(n.mean(0), 1.0);
  EXPECT_EQ(n.latent_variance, 0.1);
  // MoE: gates exp(-d^2 / (2 lambda^2)).
  const double g0 = 1.0, g1 = std::exp(-(1.0 - 0.04) / (2 * 0.25));
  const double w0 = g0 / (g0 + g1), w1 = g1 / (g0 + g1);
  auto m = ogpoe::fuse(ops, 2, FusionRule::MoE, 0.5);
  const double mm = w0 * 1.0 + w1 * 3.0;
  EXPECT_NEAR(m.mean(0), mm, 1e-14);
  EXPECT_NEAR(m.latent_variance, w0 * (0.1 + 1.0) + w1 * (0.5 + 9.0) - mm * mm, 1e-13);
}

TEST(Fusion, FarFromEveryExpertGPoEFallsBackToTheMeanOfPriors) {
  ogpoe::ExpertOpinion<1> ops[3];
  for (int i = 0; i < 3; ++i) {
    ops[i].mean << 0.0;
    ops[i].latent_variance = ops[i].prior_variance = 2.0;
    ops[i].noise_variance = 0.1;
    ops[i].squared_distance = 100.0;
  }
  auto g = ogpoe::fuse(ops, 3, FusionRule::GPoE, 0.5);
  EXPECT_NEAR(g.latent_variance, 2.0, 1e-12);
  EXPECT_TRUE(std::isfinite(g.mean(0)));
}

// --- The model ----------------------------------------------------------------------------
// The toy's model as lib/ precompiles it (K = 32, capacity 200); the toy streams batches of kB.
constexpr int kM = 10, kK = 32, kB = 20, kCapacity = 200;
using ToyModel = ogpoe::OgpoeModel<1, kM, 1, kK, kCapacity>;

ToyModel::Config toy_config(double lambda = 0.5) {
  ToyModel::Config c = ToyModel::Config::paper();
  c.lambda = lambda;
  c.input_scale(0) = 2.3;  // x scaled by its global standard deviation
  c.fit.signal_variance_lower = 0.05;
  return c;
}

// A hybrid mean that fails (NaN) for x > 1: the expert of that region cannot be trained.
void nan_right_mean(const double* x, double* out, const void*) noexcept {
  out[0] = x[0] > 1.0 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
}

// One expert's update fails, the other's succeeds: the batch is still learned (partition,
// counters, the good expert) and reported as PartialUpdate, so that a caller publishes the
// changed model; the failed expert keeps exactly its previous posterior.
TEST(OgpoeModel, APartlyFailedBatchIsLearnedAndReportedAsPartialUpdate) {
  static ToyModel model;
  model = ToyModel{};
  ToyModel::Config c = toy_config(1.0);
  c.mean_function.fn = &nan_right_mean;
  ASSERT_EQ(model.configure(c), Status::Ok);
  double X[kB], Y[kB];
  for (int i = 0; i < kB; ++i) {
    X[i] = -4.0 + 0.05 * i;
    Y[i] = std::sin(X[i]);
  }
  ASSERT_EQ(model.add_batch(X, Y, kB), Status::Ok);
  // Into the failing region: a new expert opens (a copy of its parent) and fails to train.
  for (int i = 0; i < kB; ++i) {
    X[i] = 3.0 + 0.05 * i;
    Y[i] = std::sin(X[i]);
  }
  ogpoe::BatchReport rep;
  ASSERT_EQ(model.add_batch(X, Y, kB, &rep), Status::PartialUpdate);
  EXPECT_EQ(rep.failed_updates, 1);
  EXPECT_EQ(rep.first_failure, Status::NonFiniteInput) << "the residual targets are NaN";
  ASSERT_EQ(model.experts(), 2);
  const std::int64_t right_seen = model.expert(1).samples_seen;
  const std::int64_t left_seen = model.expert(0).samples_seen;
  const double right_H = model.expert(1).H(0, 0);
  // Both regions: the left expert learns, the right one fails again and stays as it was.
  for (int i = 0; i < kB; ++i) {
    X[i] = i % 2 == 0 ? -3.5 + 0.05 * i : 3.2 + 0.05 * i;
    Y[i] = std::sin(X[i]);
  }
  ASSERT_EQ(model.add_batch(X, Y, kB, &rep), Status::PartialUpdate);
  EXPECT_EQ(rep.experts_updated, 2);
  EXPECT_EQ(rep.failed_updates, 1);
  EXPECT_EQ(model.expert(0).samples_seen, left_seen + kB / 2) << "the good expert learned";
  EXPECT_EQ(model.expert(1).samples_seen, right_seen) << "the failed expert is unchanged";
  EXPECT_EQ(model.expert(1).H(0, 0), right_H);
  EXPECT_EQ(model.batches(), 3) << "a partly learned batch counts (the snapshot version moves)";
  EXPECT_TRUE(ogpoe::model_changed(Status::PartialUpdate));
  EXPECT_FALSE(ogpoe::model_changed(Status::OptimizerFailed));
}

// Issue 15, item 6: snapshots carry the predicting thread's mean-function instance when one is
// configured, never the training thread's stateful one.
TEST(OgpoeModel, SnapshotsCarryTheirOwnMeanFunctionInstance) {
  static ToyModel model;
  static ToyModel::Snapshot snap;
  model = ToyModel{};
  int training_ctx = 0, rt_ctx = 0;
  ToyModel::Config c = toy_config();
  c.mean_function.fn = [](const double*, double* out, const void*) noexcept { out[0] = 0.0; };
  c.mean_function.context = &training_ctx;
  ASSERT_EQ(model.configure(c), Status::Ok);
  model.export_snapshot(snap);
  EXPECT_EQ(snap.mean_function.context, &training_ctx) << "stateless default: the same";
  c.snapshot_mean_function.fn = c.mean_function.fn;
  c.snapshot_mean_function.context = &rt_ctx;
  ASSERT_EQ(model.configure(c), Status::Ok);
  model.export_snapshot(snap);
  EXPECT_EQ(snap.mean_function.context, &rt_ctx);
  EXPECT_EQ(snap.mean_function.fn, c.mean_function.fn);
}

// Streams the sinc toy; returns the fused RMSE against the noise-free sinc on [-5, 5].
double run_toy(ToyModel& model, unsigned seed, FusionRule rule) {
  const ogpoe::toy::SincStream s(seed);
  for (int b = 0; b < ogpoe::toy::SincStream::kTrain / kB; ++b) {
    const Status st = model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB);
    EXPECT_EQ(st, Status::Ok) << "batch " << b;
  }
  double se = 0.0;
  for (int i = 0; i < ogpoe::toy::SincStream::kTest; ++i) {
    const double err = model.predict(&s.x_test[static_cast<std::size_t>(i)], rule).mean(0) -
                       s.y_test[static_cast<std::size_t>(i)];
    se += err * err;
  }
  return std::sqrt(se / ogpoe::toy::SincStream::kTest);
}

TEST(OgpoeModel, SincToyReachesThePapersPatternOverSeeds) {
  static ToyModel model;
  std::vector<double> gpoe, nle;
  for (unsigned seed = 0; seed < 10; ++seed) {
    model = ToyModel{};
    ASSERT_EQ(model.configure(toy_config()), Status::Ok);
    gpoe.push_back(run_toy(model, seed, FusionRule::GPoE));
    const ogpoe::toy::SincStream s(seed);
    double se = 0.0;
    for (int i = 0; i < ogpoe::toy::SincStream::kTest; ++i) {
      const double err =
          model.predict(&s.x_test[static_cast<std::size_t>(i)], FusionRule::NLE).mean(0) -
          s.y_test[static_cast<std::size_t>(i)];
      se += err * err;
    }
    nle.push_back(std::sqrt(se / ogpoe::toy::SincStream::kTest));
    EXPECT_GE(model.experts(), 3) << "seed " << seed;
    EXPECT_LE(model.experts(), 6) << "seed " << seed;
    EXPECT_EQ(model.capacity_hits(), 0);
  }
  std::sort(gpoe.begin(), gpoe.end());
  std::sort(nle.begin(), nle.end());
  const double median = 0.5 * (gpoe[4] + gpoe[5]);
  // Bound from the measured median (docs/results/toy.md) plus margin; the paper reports 0.059.
  EXPECT_LT(median, OGPOE_TOY_RMSE_BOUND) << "median gPoE RMSE";
  EXPECT_LT(median, 0.5 * (nle[4] + nle[5])) << "gPoE must beat the nearest local expert";
}

TEST(OgpoeModel, CapacityExhaustionIsCountedNotOverflowed) {
  static ToyModel model;
  model = ToyModel{};
  ToyModel::Config c = ToyModel::Config::paper();
  c.lambda = 0.1;
  c.max_experts = 2;  // the run-time cap: the same path as a full capacity K
  ASSERT_EQ(model.configure(c), Status::Ok);
  const ogpoe::toy::SincStream s(0);
  for (int b = 0; b < 5; ++b)
    ASSERT_EQ(model.add_batch(s.x.data() + b * 100, s.y.data() + b * 100, kB), Status::Ok);
  EXPECT_EQ(model.experts(), 2);
  EXPECT_GT(model.capacity_hits(), 0);
  EXPECT_EQ(model.samples(), 5 * kB);
}

TEST(OgpoeModel, BadBatchIsRejectedWholeAndChangesNothing) {
  static ToyModel model;
  model = ToyModel{};
  ASSERT_EQ(model.configure(toy_config()), Status::Ok);
  const ogpoe::toy::SincStream s(1);
  ASSERT_EQ(model.add_batch(s.x.data(), s.y.data(), kB), Status::Ok);
  static std::uint8_t before[1 << 16], after[1 << 16];
  const std::size_t n0 = model.serialize(before, sizeof before);
  ASSERT_GT(n0, 0u);
  double X[kB], Y[kB];
  std::memcpy(X, s.x.data() + 300, sizeof X);
  std::memcpy(Y, s.y.data() + 300, sizeof Y);
  Y[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(model.add_batch(X, Y, kB), Status::NonFiniteInput);
  Y[5] = 0.0;
  X[9] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(model.add_batch(X, Y, kB), Status::NonFiniteInput);
  EXPECT_EQ(model.add_batch(X, Y, kCapacity + 1), Status::InvalidArgument);
  EXPECT_EQ(model.rejected_batches(), 3);
  // Everything but the rejection counter is unchanged.
  static ToyModel copy;
  copy = ToyModel{};
  ASSERT_EQ(copy.deserialize(before, n0), Status::Ok);
  const std::size_t n1 = model.serialize(after, sizeof after);
  ASSERT_EQ(n1, n0);
  const std::size_t n2 = copy.serialize(before, sizeof before);
  ASSERT_EQ(n2, n0);
  int differing = 0;
  for (std::size_t i = 0; i < n0 - 4; ++i) differing += before[i] != after[i];
  EXPECT_LE(differing, 8);  // only the rejected-batch counter (one long)
}

TEST(OgpoeModel, SerialiseRoundTripGivesIdenticalPredictionsAndRejectsCorruption) {
  static ToyModel model, loaded;
  model = ToyModel{};
  ASSERT_EQ(model.configure(toy_config()), Status::Ok);
  run_toy(model, 2, FusionRule::GPoE);
  static std::uint8_t buf[1 << 20];
  const std::size_t n = model.serialize(buf, sizeof buf);
  ASSERT_EQ(n, model.serialized_size());
  EXPECT_EQ(model.serialize(buf, n - 1), 0u);
  loaded = ToyModel{};
  // fusion_nearest is a prediction setting, kept as configured on a load (the default's is 3).
  loaded.set_fusion_nearest(model.config().fusion_nearest);
  ASSERT_EQ(loaded.deserialize(buf, n), Status::Ok);
  EXPECT_EQ(loaded.experts(), model.experts());
  for (double x = -5.0; x <= 5.0; x += 0.37) {
    for (FusionRule r : {FusionRule::GPoE, FusionRule::BCM, FusionRule::NLE, FusionRule::MoE}) {
      const auto a = model.predict(&x, r), b = loaded.predict(&x, r);
      EXPECT_EQ(a.mean(0), b.mean(0));
      EXPECT_EQ(a.latent_variance, b.latent_variance);
    }
  }
  // One flipped bit anywhere: CorruptData, and the target is untouched.
  static ToyModel victim;
  victim = ToyModel{};
  for (std::size_t pos : {std::size_t{0}, std::size_t{40}, n / 2, n - 1}) {
    buf[pos] ^= 0x10;
    EXPECT_EQ(victim.deserialize(buf, n), Status::CorruptData) << "byte " << pos;
    buf[pos] ^= 0x10;
  }
  EXPECT_EQ(victim.deserialize(buf, n - 3), Status::CorruptData);
  EXPECT_EQ(victim.experts(), 0);
  // A different shape is refused.
  static ogpoe::OgpoeModel<1, kM, 1, 512, kCapacity> other;
  EXPECT_NE(other.deserialize(buf, n), Status::Ok);
}

TEST(OgpoeModel, SnapshotPredictsLikeTheModel) {
  static ToyModel model;
  static ToyModel::Snapshot snap;
  model = ToyModel{};
  ASSERT_EQ(model.configure(toy_config()), Status::Ok);
  run_toy(model, 3, FusionRule::GPoE);
  model.export_snapshot(snap);
  for (double x = -5.0; x <= 5.0; x += 0.41) {
    double mean = 0.0, var = 0.0;
    ASSERT_TRUE(snap.predict(&x, &mean, &var));
    const auto p = model.predict(&x);
    EXPECT_EQ(mean, p.mean(0));
    EXPECT_EQ(var, p.variance());
  }
}

TEST(OgpoeModel, HybridModeAddsTheMeanFunctionOnce) {
  static ToyModel model;
  model = ToyModel{};
  auto c = toy_config();
  c.mean_function.fn = [](const double* x, double* out, const void*) {
    out[0] = ogpoe::toy::sinc(x[0]);
  };
  ASSERT_EQ(model.configure(c), Status::Ok);
  // Targets equal to the mean function: the GP residual is ~0, predictions follow m(x) exactly
  // even where the GP has no data (x = 40).
  std::array<double, kB> X{}, Y{};
  for (int i = 0; i < kB; ++i) {
    X[static_cast<std::size_t>(i)] = -2.0 + 0.2 * i;
    Y[static_cast<std::size_t>(i)] = ogpoe::toy::sinc(X[static_cast<std::size_t>(i)]);
  }
  ASSERT_EQ(model.add_batch(X.data(), Y.data(), kB), Status::Ok);
  for (FusionRule r : {FusionRule::GPoE, FusionRule::BCM, FusionRule::MoE}) {
    double x = 0.3;
    EXPECT_NEAR(model.predict(&x, r).mean(0), ogpoe::toy::sinc(0.3), 1e-2);
    x = 40.0;
    EXPECT_NEAR(model.predict(&x, r).mean(0), ogpoe::toy::sinc(40.0), 1e-6);
  }
}

// --- Options added for SARCOS (issue 6): nearest-n fusion, shared-hyperparameter schedule ---
TEST(OgpoeModel, FusionOverTheNearestExpertsMatchesFusingThemByHand) {
  static ToyModel model;
  static ToyModel::Snapshot snap;
  model = ToyModel{};
  ASSERT_EQ(model.configure(toy_config(0.3)), Status::Ok);
  run_toy(model, 4, FusionRule::GPoE);
  const int K = model.experts();
  ASSERT_GE(K, 4);
  const double inv_scale = 1.0 / toy_config().input_scale(0);
  for (double x = -5.0; x <= 5.0; x += 0.53) {
    // The two experts whose cluster means are nearest x (scaled input space), fused by hand.
    int order[kK];
    for (int k = 0; k < K; ++k) order[k] = k;
    const double xs = x * inv_scale;
    std::sort(order, order + K, [&](int a, int b) {
      return std::fabs(model.cluster_mean(a)(0) - xs) < std::fabs(model.cluster_mean(b)(0) - xs);
    });
    ogpoe::ExpertOpinion<1> ops[2];
    for (int i = 0; i < 2; ++i) {
      const auto p = model.predict_expert(order[i], &x);
      ops[i].mean = p.mean;
      ops[i].latent_variance = p.latent_variance;
      ops[i].prior_variance = p.prior_variance;
      ops[i].noise_variance = p.noise_variance;
      const double d = model.cluster_mean(order[i])(0) - xs;
      ops[i].squared_distance = d * d;
    }
    model.set_fusion_nearest(2);
    for (FusionRule r : {FusionRule::GPoE, FusionRule::RBCM, FusionRule::MoE}) {
      const auto want = ogpoe::fuse(ops, 2, r, 0.3);
      const auto got = model.predict(&x, r);
      EXPECT_NEAR(got.mean(0), want.mean(0), 1e-12) << "x " << x;
      EXPECT_NEAR(got.latent_variance, want.latent_variance, 1e-12) << "x " << x;
    }
    // The snapshot carries the setting.
    model.export_snapshot(snap);
    EXPECT_EQ(snap.predict_fused(&x, FusionRule::GPoE).mean(0),
              model.predict(&x, FusionRule::GPoE).mean(0));
    // n = 1 is the nearest local expert; n >= K (and 0) is every expert.
    model.set_fusion_nearest(1);
    EXPECT_EQ(model.predict(&x, FusionRule::GPoE).mean(0),
              model.predict(&x, FusionRule::NLE).mean(0));
    model.set_fusion_nearest(0);
    const double all = model.predict(&x, FusionRule::GPoE).mean(0);
    model.set_fusion_nearest(K + 3);
    EXPECT_EQ(model.predict(&x, FusionRule::GPoE).mean(0), all);
    model.set_fusion_nearest(0);
  }
  auto bad = toy_config();
  bad.fusion_nearest = -1;
  static ToyModel fresh;
  fresh = ToyModel{};
  EXPECT_EQ(fresh.configure(bad), Status::InvalidArgument);
  for (double forgetting : {0.0, 1.01, std::nan("")}) {
    auto c = toy_config();
    c.fit.forgetting = forgetting;
    EXPECT_EQ(fresh.configure(c), Status::InvalidArgument) << forgetting;
  }
  auto ok = toy_config();
  ok.fit.forgetting = 0.98;
  EXPECT_EQ(fresh.configure(ok), Status::Ok);
}

TEST(OgpoeModel, SharedHyperparametersFreezeAfterTheWarmUp) {
  static ToyModel model, copy;
  model = ToyModel{};
  auto c = toy_config();
  c.shared_hyper_after_samples = 200;  // 10 batches of 20
  ASSERT_EQ(model.configure(c), Status::Ok);
  const ogpoe::toy::SincStream s(5);
  constexpr int kBatches = ogpoe::toy::SincStream::kTrain / kB;
  static std::uint8_t buf[1 << 20];
  std::size_t saved = 0;
  std::vector<long> seen_at_freeze;
  for (int b = 0; b < kBatches; ++b) {
    ogpoe::BatchReport rep;
    ASSERT_EQ(model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB, &rep), Status::Ok);
    if (b < 10) {
      EXPECT_FALSE(model.hyperparameters_frozen()) << "batch " << b;
      EXPECT_GT(rep.iterations, 0) << "batch " << b;  // theta and Z are optimised
    } else {
      EXPECT_TRUE(model.hyperparameters_frozen()) << "batch " << b;
      EXPECT_EQ(rep.iterations, 0) << "batch " << b;  // greedy Z, closed-form q(u)
    }
    if (b == 9)
      for (int k = 0; k < model.experts(); ++k)
        seen_at_freeze.push_back(model.expert(k).samples_seen);
    if (b == 12) {
      saved = model.serialize(buf, sizeof buf);
      ASSERT_GT(saved, 0u);
    }
  }
  // Every expert updated after the warm-up (or opened after it) has the one shared theta.
  const auto& shared = model.shared_hyperparameters();
  int updated_after = 0;
  for (int k = 0; k < model.experts(); ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (uk < seen_at_freeze.size() && model.expert(k).samples_seen == seen_at_freeze[uk]) continue;
    ++updated_after;
    EXPECT_EQ(model.expert(k).hyper.kernel.log_sf2, shared.kernel.log_sf2) << "expert " << k;
    EXPECT_EQ(model.expert(k).hyper.kernel.log_ell(0), shared.kernel.log_ell(0)) << "expert " << k;
    EXPECT_EQ(model.expert(k).hyper.log_sn2, shared.log_sn2) << "expert " << k;
  }
  EXPECT_GE(updated_after, 2);
  // Still a good model of the toy: the same bound as the paper's variant's median.
  double se = 0.0;
  for (int i = 0; i < ogpoe::toy::SincStream::kTest; ++i) {
    const double err = model.predict(&s.x_test[static_cast<std::size_t>(i)]).mean(0) -
                       s.y_test[static_cast<std::size_t>(i)];
    se += err * err;
  }
  const double rmse = std::sqrt(se / ogpoe::toy::SincStream::kTest);
  std::printf("shared-theta toy RMSE %.4f, %d experts\n", rmse, model.experts());
  EXPECT_LT(rmse, OGPOE_TOY_RMSE_BOUND);
  // The schedule's state survives a save/load: resuming gives bit-identical predictions.
  copy = ToyModel{};
  copy.set_fusion_nearest(c.fusion_nearest);  // a prediction setting: kept as configured
  ASSERT_EQ(copy.deserialize(buf, saved), Status::Ok);
  EXPECT_TRUE(copy.hyperparameters_frozen());
  for (int b = 13; b < kBatches; ++b)
    ASSERT_EQ(copy.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB), Status::Ok);
  for (double x = -5.0; x <= 5.0; x += 0.37)
    EXPECT_EQ(copy.predict(&x).mean(0), model.predict(&x).mean(0)) << "x " << x;
}

TEST(OgpoeModel, NoHeapOnAddBatchAndPredictAtSarcosShape) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  constexpr int D = 21, M = 50, K = 16, N = 100;
  using Model = ogpoe::OgpoeModel<D, M, 1, K, 200>;
  static Model model;
  static Eigen::Matrix<double, D, N> X;
  static Eigen::Matrix<double, 1, N> Y;
  Model::Config c = Model::Config::paper();
  c.lambda = 3.5;
  c.fit.max_iterations = 5;
  ASSERT_EQ(model.configure(c), Status::Ok);
  std::mt19937 rng(1);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::internal::set_is_malloc_allowed(false);
  std::uint64_t allocations = 0;
  double sink = 0.0;
  {
    ogpoe::test::AllocationScope scope;
    for (int b = 0; b < 4; ++b) {
      for (Eigen::Index i = 0; i < X.size(); ++i) X(i) = nd(rng) + 3.0 * b;
      for (int i = 0; i < N; ++i) Y(i) = std::sin(X(0, i));
      EXPECT_EQ(model.add_batch(X.data(), Y.data(), N), Status::Ok);
    }
    for (int i = 0; i < N; ++i) sink += model.predict(X.col(i).data()).mean(0);
    allocations = scope.count();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(model.experts(), 1);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
