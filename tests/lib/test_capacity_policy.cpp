// The capacity policy (OgpoeConfig::capacity_policy, docs/model.md "Capacity policy", eq. C1) and
// the partition in the kernel's metric after the warm-up (OgpoeConfig::lambda_lengthscales).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/toy/sinc.hpp"

namespace {

using ogpoe::CapacityPolicy;
using ogpoe::Status;

constexpr int kB = 20;
using ToyModel = ogpoe::OgpoeModel<1, 10, 1, 32, 200>;

ToyModel::Config toy_config(double lambda) {
  ToyModel::Config c = ToyModel::Config::paper();
  c.lambda = lambda;
  c.input_scale(0) = 2.3;
  c.fit.signal_variance_lower = 0.05;
  return c;
}

TEST(CapacityPolicy, GrownRadiusDoublesTheSquaredRadiusEachTimeTheFreeCapacityHalves) {
  const double r = 0.7;
  EXPECT_EQ(ogpoe::grown_radius(r, 0, 512), r);
  EXPECT_EQ(ogpoe::grown_radius(r, 255, 512), r);                              // free 257 > 256
  EXPECT_DOUBLE_EQ(ogpoe::grown_radius(r, 256, 512), r * std::sqrt(2.0));      // free half
  EXPECT_DOUBLE_EQ(ogpoe::grown_radius(r, 384, 512), 2.0 * r);                 // a quarter free
  EXPECT_DOUBLE_EQ(ogpoe::grown_radius(r, 511, 512), r * std::pow(2.0, 4.5));  // j = 9
  EXPECT_EQ(ogpoe::grown_radius(r, 512, 512), std::numeric_limits<double>::infinity());
  EXPECT_EQ(ogpoe::grown_radius(r, 0, 1), r);
  // Non-decreasing in the count, for every limit.
  for (int limit = 1; limit <= 70; ++limit) {
    double last = 0.0;
    for (int count = 0; count <= limit; ++count) {
      const double g = ogpoe::grown_radius(r, count, limit);
      EXPECT_GE(g, last) << "limit " << limit << " count " << count;
      last = g;
    }
  }
}

// A radius too fine for the capacity: Nearest forces many samples into the nearest cluster;
// GrowRadius opens ever coarser clusters, and a sample is forced only once every slot is used.
TEST(CapacityPolicy, GrowRadiusKeepsTheCapacityAndCountsEverySample) {
  constexpr int kLimit = 8;
  static ToyModel nearest, grow;
  long hits_nearest = 0;
  for (CapacityPolicy policy : {CapacityPolicy::Nearest, CapacityPolicy::GrowRadius}) {
    ToyModel& model = policy == CapacityPolicy::Nearest ? nearest : grow;
    model = ToyModel{};
    ToyModel::Config c = toy_config(0.2);
    c.max_experts = kLimit;
    c.capacity_policy = policy;
    ASSERT_EQ(model.configure(c), Status::Ok);
    for (unsigned seed : {0u, 1u, 2u}) {
      const ogpoe::toy::SincStream s(seed);
      for (int b = 0; b < ogpoe::toy::SincStream::kTrain / kB; ++b) {
        ogpoe::BatchReport rep;
        const Status st = model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB, &rep);
        ASSERT_TRUE(st == Status::Ok || st == Status::PartialUpdate) << "batch " << b;
        ASSERT_LE(rep.experts_after, kLimit);
        if (policy == CapacityPolicy::GrowRadius && rep.capacity_hits > 0) {
          EXPECT_EQ(rep.experts_after, kLimit) << "a hit before the capacity is full, batch " << b;
        }
      }
    }
    EXPECT_EQ(model.samples(), 3 * ogpoe::toy::SincStream::kTrain);
    std::int64_t in_clusters = 0;
    for (int k = 0; k < model.experts(); ++k) in_clusters += model.cluster_samples(k);
    EXPECT_EQ(in_clusters, model.samples()) << "no sample lost from the counts";
    if (policy == CapacityPolicy::Nearest) hits_nearest = static_cast<long>(model.capacity_hits());
  }
  // Measured 467 and 207 (a radius 2^(j/2) larger can grow at most sqrt(K)-fold: 2.8x at K 8).
  EXPECT_GT(hits_nearest, 300);
  EXPECT_LT(grow.capacity_hits(), hits_nearest / 2);
  std::printf("capacity hits at K = %d: nearest %ld, grow-radius %ld of %d samples\n", kLimit,
              hits_nearest, static_cast<long>(grow.capacity_hits()),
              3 * ogpoe::toy::SincStream::kTrain);
  // The policy survives a save/load.
  static std::uint8_t buf[1 << 20];
  const std::size_t n = grow.serialize(buf, sizeof buf);
  ASSERT_GT(n, 0u);
  static ToyModel copy;
  copy = ToyModel{};
  ASSERT_EQ(copy.deserialize(buf, n), Status::Ok);
  EXPECT_EQ(copy.config().capacity_policy, CapacityPolicy::GrowRadius);
}

// After the warm-up the partition measures distances in units of the shared lengthscale: a sample
// just beyond lambda_lengthscales * l (scaled units) from every mean opens a cluster, one just
// inside does not, whatever lambda (scaled units) says.
TEST(CapacityPolicy, AfterTheWarmUpThePartitionUsesTheSharedLengthscales) {
  static ToyModel model, inside, beyond;
  model = ToyModel{};
  ToyModel::Config c = toy_config(0.5);
  c.shared_hyper_after_samples = 200;
  c.lambda_lengthscales = 1.5;
  ASSERT_EQ(model.configure(c), Status::Ok);
  const ogpoe::toy::SincStream s(3);
  for (int b = 0; b < 12; ++b)
    ASSERT_EQ(model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB), Status::Ok);
  ASSERT_TRUE(model.hyperparameters_frozen());
  const double ell = std::exp(model.shared_hyperparameters().kernel.log_ell(0));
  double top = -std::numeric_limits<double>::infinity();  // the largest cluster mean (scaled)
  for (int k = 0; k < model.experts(); ++k) top = std::fmax(top, model.cluster_mean(k)(0));
  const double radius = 1.5 * ell;
  ASSERT_GT(std::fabs(radius - 0.5), 0.05) << "the test needs l * 1.5 != lambda";
  static std::uint8_t buf[1 << 20];
  const std::size_t n = model.serialize(buf, sizeof buf);
  ASSERT_GT(n, 0u);
  for (double factor : {0.98, 1.02}) {
    ToyModel& m = factor < 1.0 ? inside : beyond;
    m = ToyModel{};
    ASSERT_EQ(m.deserialize(buf, n), Status::Ok);  // the metric is restored from the blob
    const int before = m.experts();
    const double x = (top + factor * radius) * 2.3;  // data units (input_scale 2.3)
    const double y = 0.0;
    ASSERT_EQ(m.add_batch(&x, &y, 1), Status::Ok);
    EXPECT_EQ(m.experts(), before + (factor < 1.0 ? 0 : 1)) << "factor " << factor;
  }
}

// A radius so coarse that one cluster takes everything: with novelty splits, samples where that
// expert is unsure open clusters of their own (at most half the capacity), and nothing is lost.
TEST(NoveltySplits, OpenClustersWhereTheNearestExpertIsUnsure) {
  static ToyModel plain, split;
  for (double tau : {0.0, 0.5}) {
    ToyModel& model = tau > 0.0 ? split : plain;
    model = ToyModel{};
    ToyModel::Config c = toy_config(100.0);
    c.novelty_variance = tau;
    ASSERT_EQ(model.configure(c), Status::Ok);
    const ogpoe::toy::SincStream s(4);
    for (int b = 0; b < ogpoe::toy::SincStream::kTrain / kB; ++b)
      ASSERT_EQ(model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB), Status::Ok);
    std::int64_t in_clusters = 0;
    for (int k = 0; k < model.experts(); ++k) in_clusters += model.cluster_samples(k);
    EXPECT_EQ(in_clusters, model.samples());
  }
  EXPECT_EQ(plain.experts(), 1);
  EXPECT_GT(split.experts(), 2);
  EXPECT_LE(split.experts(), 32 / 2 + 1);  // the last split may take the 17th slot
  EXPECT_EQ(split.capacity_hits(), 0);
  std::printf("lambda 100: %d expert(s) without novelty splits, %d with tau 0.5\n", plain.experts(),
              split.experts());
}

// The shared theta from the reservoir: fitted at the warm-up's end and refitted as the stream
// doubles; a model saved mid-stream and resumed continues bit-identically (the reservoir, its
// generator state and the refit schedule are in the blob). Its accuracy on the toy is a measured
// regression bound, not a target: every refit moves theta under experts that have learned, and
// that costs accuracy (0.128 against 0.053 without the reservoir; docs/results/robots.md).
// Returns the toy's test RMSE of a stream of `rows` reservoir rows.
double reservoir_run(int rows) {
  static ToyModel model, copy;
  static ToyModel::HyperFit workspace;  // shared: the two models run one after the other
  model = ToyModel{};
  ToyModel::Config c = toy_config(0.5);
  c.shared_hyper_after_samples = 100;
  c.shared_hyper_from_reservoir = true;
  c.reservoir_rows = rows;
  EXPECT_EQ(model.configure(c), Status::InvalidArgument) << "a reservoir fit needs a workspace";
  model.attach_hyper_fit(&workspace);
  EXPECT_EQ(model.configure(c), Status::Ok);
  const ogpoe::toy::SincStream s(6);
  constexpr int kBatches = ogpoe::toy::SincStream::kTrain / kB;
  static std::uint8_t buf[1 << 20];
  std::size_t saved = 0;
  for (int b = 0; b < kBatches; ++b) {
    EXPECT_EQ(model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB), Status::Ok);
    if (b == 7) {
      saved = model.serialize(buf, sizeof buf);
      EXPECT_GT(saved, 0u);
    }
  }
  EXPECT_TRUE(model.hyperparameters_frozen());
  EXPECT_EQ(model.failed_updates(), 0);
  copy = ToyModel{};
  EXPECT_EQ(copy.deserialize(buf, saved), Status::InvalidArgument) << "no workspace attached";
  copy.attach_hyper_fit(&workspace);
  copy.set_fusion_nearest(c.fusion_nearest);  // a prediction setting: kept as configured
  EXPECT_EQ(copy.deserialize(buf, saved), Status::Ok);
  for (int b = 8; b < kBatches; ++b)
    EXPECT_EQ(copy.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB), Status::Ok);
  EXPECT_EQ(copy.shared_hyperparameters().kernel.log_ell(0),
            model.shared_hyperparameters().kernel.log_ell(0));
  double se = 0.0;
  for (int i = 0; i < ogpoe::toy::SincStream::kTest; ++i) {
    const double x = s.x_test[static_cast<std::size_t>(i)];
    EXPECT_EQ(copy.predict(&x).mean(0), model.predict(&x).mean(0)) << "x " << x;
    const double err = model.predict(&x).mean(0) - s.y_test[static_cast<std::size_t>(i)];
    se += err * err;
  }
  const double rmse = std::sqrt(se / ogpoe::toy::SincStream::kTest);
  std::printf("reservoir-theta toy, %d rows: RMSE %.4f, %d experts, l %.3f\n", rows, rmse,
              model.experts(), std::exp(model.shared_hyperparameters().kernel.log_ell(0)));
  return rmse;
}

TEST(ReservoirTheta, ResumesBitIdenticallyAndModelsTheToy) {
  EXPECT_LT(reservoir_run(100), 0.16);
}

// 400 rows (the toy's 500 samples fill them before the third fit): the fit beyond 100 rows, the
// resume, and the blob, which holds exactly the configured rows.
TEST(ReservoirTheta, FourHundredRowsResumeBitIdenticallyAndAreSerialised) {
  EXPECT_LT(reservoir_run(400), 0.08);  // measured 0.063 (2026-12-21); 100 rows: 0.128
  static ToyModel a, b;
  static ToyModel::HyperFit workspace;
  a = ToyModel{};
  b = ToyModel{};
  a.attach_hyper_fit(&workspace);
  b.attach_hyper_fit(&workspace);
  ToyModel::Config c = toy_config(0.5);
  c.shared_hyper_after_samples = 100;
  c.shared_hyper_from_reservoir = true;
  ASSERT_EQ(a.configure(c), Status::Ok);
  c.reservoir_rows = 400;
  ASSERT_EQ(b.configure(c), Status::Ok);
  EXPECT_EQ(b.serialized_size() - a.serialized_size(), std::size_t{300 * (1 + 1) * 8});
  c.reservoir_rows = 1;
  EXPECT_EQ(a.configure(c), Status::InvalidArgument);
}

}  // namespace
