// The reservoir fit off the update path (OgpoeConfig::reservoir_fit_deferred, ReservoirFit):
// add_batch() only sets the job up and says so, the caller runs it and adopts the result between
// batches. Checked against the inline fit (the same job, so the same theta to the bit), the
// protocol (no second request while one is outstanding, adopt before run refused), a save while a
// fit is outstanding (requested again after the load), and no heap in run().
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "alloc_counter.hpp"
#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/toy/sinc.hpp"

namespace {

using ogpoe::Status;

constexpr int kB = 20;
using ToyModel = ogpoe::OgpoeModel<1, 10, 1, 32, 200>;
constexpr int kBatches = ogpoe::toy::SincStream::kTrain / kB;

ToyModel::Config reservoir_config(bool deferred) {
  ToyModel::Config c = ToyModel::Config::paper();
  c.lambda = 0.5;
  c.input_scale(0) = 2.3;
  c.fit.signal_variance_lower = 0.05;
  c.shared_hyper_after_samples = 100;
  c.shared_hyper_from_reservoir = true;
  c.reservoir_rows = 400;
  c.reservoir_fit_deferred = deferred;
  return c;
}

bool same_theta(const ogpoe::GpHyperparameters<1>& a, const ogpoe::GpHyperparameters<1>& b) {
  return a.kernel.log_sf2 == b.kernel.log_sf2 && a.kernel.log_ell(0) == b.kernel.log_ell(0) &&
         a.log_sn2 == b.log_sn2;
}

TEST(ReservoirFitDeferred, RequestsWhereTheInlineFitRunsAndAdoptsTheSameTheta) {
  static ToyModel inline_model, deferred;
  static ToyModel::HyperFit inline_ws, deferred_ws;
  inline_model = ToyModel{};
  deferred = ToyModel{};
  inline_model.attach_hyper_fit(&inline_ws);
  deferred.attach_hyper_fit(&deferred_ws);
  ASSERT_EQ(inline_model.configure(reservoir_config(false)), Status::Ok);
  ASSERT_EQ(deferred.configure(reservoir_config(true)), Status::Ok);
  EXPECT_EQ(deferred.adopt_hyper_fit(), Status::InvalidArgument) << "nothing requested";
  const ogpoe::toy::SincStream s(6);
  int requests = 0;
  for (int b = 0; b < kBatches; ++b) {
    const double* x = s.x.data() + b * kB;
    const double* y = s.y.data() + b * kB;
    const auto before = inline_model.shared_hyperparameters();
    ASSERT_EQ(inline_model.add_batch(x, y, kB), Status::Ok);
    ogpoe::BatchReport rep;
    ASSERT_EQ(deferred.add_batch(x, y, kB, &rep), Status::Ok);
    const bool inline_fitted = !same_theta(before, inline_model.shared_hyperparameters());
    if (!rep.hyper_fit_requested) {
      EXPECT_FALSE(inline_fitted) << "batch " << b << ": the inline model fitted, no request";
      continue;
    }
    ++requests;
    EXPECT_TRUE(deferred.hyper_fit_outstanding());
    EXPECT_EQ(deferred.adopt_hyper_fit(), Status::InvalidArgument) << "adopted before run()";
    ASSERT_EQ(deferred_ws.run(), Status::Ok);
    ASSERT_EQ(deferred.adopt_hyper_fit(), Status::Ok);
    EXPECT_FALSE(deferred.hyper_fit_outstanding());
    // The job depends on the reservoir, the warm start (the shared theta) and the bounds only, not
    // on the experts (which differ from here on: the deferred model learnt this batch under the
    // old theta), so every fit equals the inline model's to the bit.
    EXPECT_TRUE(
        same_theta(deferred.shared_hyperparameters(), inline_model.shared_hyperparameters()))
        << "batch " << b;
  }
  // W = 100 and doublings: the fits at 100, 200 and 400 samples.
  EXPECT_EQ(requests, 3);
  EXPECT_EQ(deferred.failed_updates(), 0);
}

TEST(ReservoirFitDeferred, NoSecondRequestWhileOutstandingAndASaveRequestsAgainAfterTheLoad) {
  static ToyModel model, resumed;
  static ToyModel::HyperFit ws, ws2;
  model = ToyModel{};
  model.attach_hyper_fit(&ws);
  ASSERT_EQ(model.configure(reservoir_config(true)), Status::Ok);
  const ogpoe::toy::SincStream s(6);
  static std::uint8_t buf[1 << 20];
  std::size_t saved = 0;
  int requests = 0;
  int first_request = -1;
  for (int b = 0; b < kBatches; ++b) {
    ogpoe::BatchReport rep;
    ASSERT_EQ(model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB, &rep), Status::Ok);
    if (rep.hyper_fit_requested) {
      ++requests;
      if (first_request < 0) first_request = b;
    }
    if (first_request >= 0 && saved == 0) {
      saved = model.serialize(buf, sizeof buf);
      ASSERT_GT(saved, 0u);
    }
  }
  // Never run: the first request stays outstanding and no other is made.
  EXPECT_EQ(requests, 1);
  EXPECT_TRUE(model.hyper_fit_outstanding());
  // The blob written while it was outstanding: the job was in the writer's workspace, so the
  // loaded model requests it again at its next batch.
  resumed = ToyModel{};
  resumed.attach_hyper_fit(&ws2);
  ASSERT_EQ(resumed.deserialize(buf, saved), Status::Ok);
  EXPECT_FALSE(resumed.hyper_fit_outstanding());
  ogpoe::BatchReport rep;
  const int b = first_request + 1;
  ASSERT_EQ(resumed.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB, &rep), Status::Ok);
  EXPECT_TRUE(rep.hyper_fit_requested);
  ASSERT_EQ(ws2.run(), Status::Ok);
  EXPECT_EQ(resumed.adopt_hyper_fit(), Status::Ok);
}

TEST(ReservoirFitDeferred, RunUsesNoHeap) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  static ToyModel model;
  static ToyModel::HyperFit ws;
  model = ToyModel{};
  model.attach_hyper_fit(&ws);
  ASSERT_EQ(model.configure(reservoir_config(true)), Status::Ok);
  const ogpoe::toy::SincStream s(6);
  for (int b = 0; b < kBatches; ++b) {
    ogpoe::BatchReport rep;
    ogpoe::test::AllocationScope scope;
    ASSERT_EQ(model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB, &rep), Status::Ok);
    if (rep.hyper_fit_requested) {
      ASSERT_EQ(ws.run(), Status::Ok);
      ASSERT_EQ(model.adopt_hyper_fit(), Status::Ok);
    }
    EXPECT_EQ(scope.count(), 0u) << "batch " << b;
  }
}

}  // namespace
