// The OGPoE model satisfies the runtime's Learner concept and survives the hand-off as bytes.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <type_traits>

#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/runtime/learner.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/shapes/6x25x3x200.hpp"
#include "ogpoe/toy/sinc.hpp"

namespace {

// The shapes lib/ precompiles (ogpoe::shapes): linked, not compiled again.
using ToyModel = ogpoe::OgpoeModel<1, 10, 1, 32, 200>;
using CtrModel = ogpoe::OgpoeModel<6, 25, 3, 64, 200>;
static_assert(ogpoe::runtime::check_learner<ToyModel>());
static_assert(ogpoe::runtime::check_learner<CtrModel>());
static_assert(std::is_trivially_copyable_v<CtrModel::Snapshot>);

TEST(ModelAsLearner, SnapshotCopiedAsBytesPredictsLikeTheModel) {
  auto model = std::make_unique<ToyModel>();
  ToyModel::Config c = ToyModel::Config::paper();
  c.lambda = 0.5;
  c.input_scale(0) = 2.3;
  ASSERT_EQ(model->configure(c), ogpoe::Status::Ok);
  const ogpoe::toy::SincStream s(7);
  for (int b = 0; b < 10; ++b)
    ASSERT_EQ(model->add_batch(s.x.data() + 20 * b, s.y.data() + 20 * b, 20), ogpoe::Status::Ok);
  auto snap = std::make_unique<ToyModel::Snapshot>();
  model->export_snapshot(*snap);
  auto copy = std::make_unique<ToyModel::Snapshot>();
  std::memcpy(copy.get(), snap.get(), sizeof(ToyModel::Snapshot));  // what a triple buffer does
  for (double x = -4.0; x <= 1.0; x += 0.25) {
    double mean = 0.0, var = 0.0;
    ASSERT_TRUE(copy->predict(&x, &mean, &var));
    const auto p = model->predict(&x);
    EXPECT_EQ(mean, p.mean(0));
    EXPECT_EQ(var, p.variance());
  }
  EXPECT_EQ(copy->count, model->experts());
}

}  // namespace
