// Retraining from a complete reservoir (OgpoeConfig::reservoir_retrain, docs/model.md): a fit
// adopted while the reservoir holds every sample seen retrains each expert from those samples
// under the new theta. Checked: the retrained experts against experts trained from scratch on the
// same samples (to the bit), no retraining once the reservoir samples, the sorted toy that the
// re-weighing alone fails, the blob, and no heap.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "alloc_counter.hpp"
#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/toy/sinc.hpp"

namespace {

using ogpoe::Status;
using ToyModel = ogpoe::OgpoeModel<1, 10, 1, 32, 200>;
using Trainer = ogpoe::ExpertTrainer<1, 10, 1, 200>;
constexpr int kB = 20;
constexpr int kBatches = ogpoe::toy::SincStream::kTrain / kB;
constexpr double kScale = 2.3;

// The `reservoir` configuration's model settings at the toy's scale, with W samples of warm-up.
ToyModel::Config retrain_config(bool retrain, bool deferred, long W = 50) {
  ToyModel::Config c = ToyModel::Config::paper();
  c.lambda = 1.5;  // in scaled units, as the configuration
  c.input_scale(0) = kScale;
  c.shared_hyper_after_samples = W;
  c.shared_hyper_from_reservoir = true;
  c.reservoir_rows = 400;
  c.reservoir_fit_deferred = deferred;
  c.reservoir_retrain = retrain;
  c.fit.max_iterations = 0;
  c.capacity_policy = ogpoe::CapacityPolicy::GrowRadius;
  return c;
}

double toy_rmse(const ToyModel& model, const ogpoe::toy::SincStream& s) {
  double se = 0.0;
  for (int i = 0; i < ogpoe::toy::SincStream::kTest; ++i) {
    const double e = model.predict(&s.x_test[static_cast<std::size_t>(i)]).mean(0) -
                     s.y_test[static_cast<std::size_t>(i)];
    se += e * e;
  }
  return std::sqrt(se / ogpoe::toy::SincStream::kTest);
}

// While the reservoir holds every sample, the adopted fit retrains each expert from scratch on the
// samples nearest its cluster mean, under the shared theta: the same as a trainer given those
// samples (in stream order) and the frozen options, to the bit.
TEST(ReservoirRetrain, RetrainedExpertsEqualExpertsTrainedFromScratchOnTheirSamples) {
  static ToyModel model;
  static ToyModel::HyperFit ws;
  static Trainer trainer;
  model = ToyModel{};
  model.attach_hyper_fit(&ws);
  const ToyModel::Config c = retrain_config(true, true);
  ASSERT_EQ(model.configure(c), Status::Ok);
  const ogpoe::toy::SincStream s(3);
  std::vector<double> xs, ys;  // the scaled inputs and targets seen so far
  int checked = 0, kept = 0;
  bool chunked = false;
  static ToyModel::Expert before[32];
  for (int b = 0; b < kBatches; ++b) {
    ogpoe::BatchReport rep;
    ASSERT_EQ(model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB, &rep), Status::Ok);
    const int seen_before = b * kB;  // the fit was set up from the samples before this batch
    for (int i = b * kB; i < (b + 1) * kB; ++i) {
      xs.push_back((s.x[static_cast<std::size_t>(i)] - 0.0) * (1.0 / kScale));
      ys.push_back(s.y[static_cast<std::size_t>(i)]);
    }
    if (!rep.hyper_fit_requested) continue;
    ASSERT_EQ(ws.run(), Status::Ok);
    for (int k = 0; k < model.experts(); ++k) before[k] = model.expert(k);
    ASSERT_EQ(model.adopt_hyper_fit(), Status::Ok);
    const int rows = seen_before + kB;
    if (rows > 400) {
      // The reservoir samples the stream now: the experts take the theta at their next update.
      for (int k = 0; k < model.experts(); ++k)
        EXPECT_TRUE(model.expert(k).P == before[k].P && model.expert(k).Z == before[k].Z &&
                    model.expert(k).hyper.log_sn2 == before[k].hyper.log_sn2);
      ++kept;
      continue;
    }
    // The reservoir holds every sample seen (this batch's too): all of them are retrained on.
    ogpoe::ExpertFitOptions frozen = c.fit;
    frozen.lengthscale_upper = std::fmin(frozen.lengthscale_upper, 2.0 * c.lambda);
    frozen.freeze_hyperparameters = true;
    frozen.max_iterations = c.frozen_max_iterations;
    for (int k = 0; k < model.experts(); ++k) {
      std::vector<double> xk, yk;
      for (int j = 0; j < rows; ++j) {
        int best = 0;
        double d2 = std::pow(model.cluster_mean(0)(0) - xs[static_cast<std::size_t>(j)], 2);
        for (int q = 1; q < model.experts(); ++q) {
          const double d = std::pow(model.cluster_mean(q)(0) - xs[static_cast<std::size_t>(j)], 2);
          if (d < d2) {
            d2 = d;
            best = q;
          }
        }
        if (best != k) continue;
        xk.push_back(xs[static_cast<std::size_t>(j)]);
        yk.push_back(ys[static_cast<std::size_t>(j)]);
      }
      if (xk.empty()) continue;
      // In stream order, in batches of at most the batch capacity (200): a fresh fit, then
      // online updates under the same theta.
      static ToyModel::Expert ref;
      ref = ToyModel::Expert{};
      ref.hyper = model.shared_hyperparameters();
      const int nk = static_cast<int>(xk.size());
      for (int at = 0; at < nk; at += 200) {
        const int m = nk - at < 200 ? nk - at : 200;
        ASSERT_EQ(trainer.update(ref, xk.data() + at, yk.data() + at, m, frozen), Status::Ok);
      }
      chunked = chunked || nk > 200;
      const ToyModel::Expert& got = model.expert(k);
      EXPECT_TRUE(got.Z == ref.Z) << "fit at " << seen_before << ", expert " << k;
      EXPECT_TRUE(got.P == ref.P && got.H == ref.H && got.const_term == ref.const_term);
      EXPECT_TRUE(got.alpha == ref.alpha && got.Cvar == ref.Cvar);
      EXPECT_EQ(got.hyper.log_sn2, model.shared_hyperparameters().log_sn2);
    }
    ++checked;
  }
  // W = 50 in batches of 20: fits at 60, 120 and 240 samples retrain, the one at 480 does not.
  EXPECT_EQ(checked, 3);
  EXPECT_EQ(kept, 1);
  EXPECT_TRUE(chunked) << "an expert retrained on more samples than one batch holds";
  EXPECT_EQ(model.failed_updates(), 0);
}

// The sorted toy, with a fit at 50 samples (50 D) and its doublings: re-weighed under each new
// theta, the experts of the stream's start keep what they learnt under the start theta and the
// earlier fits (and, sorted, never see data again); retrained, they are consistent with the last
// fit. Measured 2026-12-21 (seeds 0-3), RMSE: see the printout.
TEST(ReservoirRetrain, ModelsTheSortedToyThatReWeighingAloneFails) {
  static ToyModel with, without;
  static ToyModel::HyperFit ws;
  for (unsigned seed = 0; seed < 4; ++seed) {
    with = ToyModel{};
    without = ToyModel{};
    with.attach_hyper_fit(&ws);
    without.attach_hyper_fit(&ws);
    ASSERT_EQ(with.configure(retrain_config(true, false)), Status::Ok);
    ASSERT_EQ(without.configure(retrain_config(false, false)), Status::Ok);
    const ogpoe::toy::SincStream s(seed);
    for (int b = 0; b < kBatches; ++b) {
      ASSERT_EQ(with.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB), Status::Ok);
      ASSERT_EQ(without.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB), Status::Ok);
    }
    const double r_with = toy_rmse(with, s), r_without = toy_rmse(without, s);
    std::printf("sorted toy seed %u: RMSE %.4f retrained (K %d), %.4f re-weighed (K %d)\n", seed,
                r_with, with.experts(), r_without, without.experts());
    EXPECT_LT(r_with, 0.11);
    EXPECT_LT(r_with, r_without);
    EXPECT_EQ(with.failed_updates(), 0);
  }
}

TEST(ReservoirRetrain, TheOptionIsSerialisedAndAResumedModelContinuesBitIdentically) {
  static ToyModel a, b;
  static ToyModel::HyperFit ws;
  static std::uint8_t buf[1 << 20];
  a = ToyModel{};
  a.attach_hyper_fit(&ws);
  ASSERT_EQ(a.configure(retrain_config(true, false)), Status::Ok);
  const ogpoe::toy::SincStream s(2);
  for (int b0 = 0; b0 < 7; ++b0)
    ASSERT_EQ(a.add_batch(s.x.data() + b0 * kB, s.y.data() + b0 * kB, kB), Status::Ok);
  const std::size_t n = a.serialize(buf, sizeof buf);
  ASSERT_GT(n, 0u);
  b = ToyModel{};
  b.attach_hyper_fit(&ws);
  ASSERT_EQ(b.deserialize(buf, n), Status::Ok);
  EXPECT_TRUE(b.config().reservoir_retrain);
  for (int b0 = 7; b0 < kBatches; ++b0) {
    ASSERT_EQ(a.add_batch(s.x.data() + b0 * kB, s.y.data() + b0 * kB, kB), Status::Ok);
    ASSERT_EQ(b.add_batch(s.x.data() + b0 * kB, s.y.data() + b0 * kB, kB), Status::Ok);
  }
  for (int i = 0; i < ogpoe::toy::SincStream::kTest; i += 37) {
    const double* x = &s.x_test[static_cast<std::size_t>(i)];
    EXPECT_EQ(a.predict(x).mean(0), b.predict(x).mean(0));
  }
}

TEST(ReservoirRetrain, AdoptingAndRetrainingUseNoHeap) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  static ToyModel model;
  static ToyModel::HyperFit ws;
  model = ToyModel{};
  model.attach_hyper_fit(&ws);
  ASSERT_EQ(model.configure(retrain_config(true, true)), Status::Ok);
  const ogpoe::toy::SincStream s(1);
  int fits = 0;
  const ogpoe::test::AllocationScope scope;
  for (int b = 0; b < kBatches; ++b) {
    ogpoe::BatchReport rep;
    ASSERT_EQ(model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB, &rep), Status::Ok);
    if (!rep.hyper_fit_requested) continue;
    ASSERT_EQ(ws.run(), Status::Ok);
    ASSERT_EQ(model.adopt_hyper_fit(), Status::Ok);
    ++fits;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(fits, 4);
}

}  // namespace
