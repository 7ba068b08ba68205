// CtrLearner, the runtime's Learner of the CTR experiments: learned + hybrid model side by side,
// no mutable state shared between the worker and the RT loop, checkpoint round trip.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <vector>

#include "ctr_learner.hpp"
#include "ogpoe/ctr/trajectory.hpp"
#include "ogpoe/ctr/true_robot.hpp"
#include "ogpoe/runtime/learner.hpp"

namespace ex = ogpoe::ctr::experiments;
namespace ctr = ogpoe::ctr;

static_assert(ogpoe::runtime::check_learner<ex::CtrLearner>());

namespace {

struct Data {
  std::vector<double> X, Y;  // 6 x n, 3 x n (mm)
  int n = 0;
};

Data samples(int n, std::uint64_t seed) {
  const ctr::JointVector home = ctr::rucker2010_home();
  std::vector<ctr::JointVector> q(static_cast<std::size_t>(n));
  ctr::near_home_samples(home, seed, q.data(), n);
  ctr::TrueRobot robot(ctr::rucker2010_design(), ctr::default_true_robot_params());
  Data d;
  d.n = n;
  for (int i = 0; i < n; ++i) {
    ctr::TipState t;
    EXPECT_EQ(robot.move_to(q[static_cast<std::size_t>(i)], t), ogpoe::Status::Ok);
    for (int j = 0; j < 6; ++j) d.X.push_back(q[static_cast<std::size_t>(i)](j));
    for (int k = 0; k < 3; ++k) d.Y.push_back(1e3 * t.position_m(k));
  }
  return d;
}

struct Rig {
  ctr::CosseratModel rt_solver{ctr::rucker2010_design()};
  ex::CosseratMean rt_mean;
  std::unique_ptr<ex::CtrLearner> learner;
  explicit Rig(ex::LearnedMean mean = ex::LearnedMean::Constant, bool library_default = false) {
    rt_mean.model = &rt_solver;
    ex::ExperimentOptions o;
    o.learned_mean = mean;
    o.library_default = library_default;
    learner = std::make_unique<ex::CtrLearner>(o, ctr::rucker2010_home(), ctr::rucker2010_design(),
                                               &rt_mean, 64);
  }
  void train(const Data& init, const Data& more) {
    ASSERT_EQ(learner->add_batch(init.X.data(), init.Y.data(), init.n), ogpoe::Status::Ok);
    for (int i = 0; i < more.n; ++i)
      ASSERT_EQ(learner->add_batch(more.X.data() + 6 * i, more.Y.data() + 3 * i, 1),
                ogpoe::Status::Ok);
  }
};

}  // namespace

TEST(CtrLearner, SnapshotUsesTheRtSideMeanAndItsOwnCopyOfTheLearnedMean) {
  Rig rig;
  rig.train(samples(50, 1), samples(10, 2));
  auto snap = std::make_unique<ex::CtrLearner::Snapshot>();
  rig.learner->export_snapshot(*snap);
  EXPECT_EQ(snap->samples, 60);
  EXPECT_EQ(snap->learned.count, rig.learner->learned().experts());
  // No pointer into the worker's state: the hybrid mean is the RT side's solver, the learned
  // mean's parameters live in the snapshot itself.
  EXPECT_EQ(snap->hybrid.mean_function.context, &rig.rt_mean);
  EXPECT_EQ(snap->learned.mean_function.context, &snap->learned_mean);
  EXPECT_NE(snap->hybrid.mean_function.context,
            rig.learner->hybrid().config().mean_function.context);
  EXPECT_NE(snap->learned.mean_function.context,
            rig.learner->learned().config().mean_function.context);
  // ... and it predicts what the worker's models predict.
  const Data probe = samples(5, 3);
  for (int i = 0; i < probe.n; ++i) {
    const double* x = probe.X.data() + 6 * i;
    double m[3], v[3], mh[3], vh[3];
    ASSERT_TRUE(snap->learned.predict(x, m, v));
    ASSERT_TRUE(snap->predict(x, mh, vh));  // the runtime's interface: the hybrid model
    const auto pl = rig.learner->learned().predict(x);
    const auto ph = rig.learner->hybrid().predict(x);
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(m[k], pl.mean(k));
      EXPECT_NEAR(mh[k], ph.mean(k), 1e-6) << "same Cosserat mean, different warm start";
    }
  }
  EXPECT_EQ(rig.rt_mean.failures, 0);
}

TEST(CtrLearner, ConstantMeanIsTheAverageOfTheFirstBatch) {
  Rig rig;
  const Data init = samples(50, 4);
  rig.train(init, Data{});
  auto snap = std::make_unique<ex::CtrLearner::Snapshot>();
  rig.learner->export_snapshot(*snap);
  for (int k = 0; k < 3; ++k) {
    double mean = 0.0;
    for (int i = 0; i < init.n; ++i) mean += init.Y[static_cast<std::size_t>(3 * i + k)];
    EXPECT_NEAR(snap->learned_mean.w[k][0], mean / init.n, 1e-9);
    for (int f = 1; f < ex::kMeanFeatures; ++f) EXPECT_EQ(snap->learned_mean.w[k][f], 0.0);
  }
}

TEST(CtrLearner, LinearMeanFitsAnAffineMapExactly) {
  // y = A (q - q0) / s + b is reproduced by the least-squares mean (ridge 1e-9 per sample).
  ex::MeanFitter f(
      ex::LearnedMean::Linear, ctr::rucker2010_home().data(),
      ex::model_config(ex::ExperimentOptions{}, ctr::rucker2010_home()).input_scale.data());
  const Data d = samples(50, 5);
  std::vector<double> Y(static_cast<std::size_t>(3 * d.n));
  ex::MeanParams truth = f.params();
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < ex::kMeanFeatures; ++j) truth.w[k][j] = 10.0 * k + j - 3.0;
  for (int i = 0; i < d.n; ++i)
    ex::MeanParams::evaluate(d.X.data() + 6 * i, Y.data() + 3 * i, &truth);
  f.add(d.X.data(), Y.data(), d.n);
  f.refit();
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < ex::kMeanFeatures; ++j)
      EXPECT_NEAR(f.params().w[k][j], truth.w[k][j], 1e-3) << k << "," << j;
}

TEST(CtrLearner, CheckpointRoundTripAndCorruptionIsRejected) {
  Rig a(ex::LearnedMean::Linear);
  a.train(samples(50, 6), samples(5, 7));
  std::vector<std::uint8_t> buf(a.learner->serialized_size());
  ASSERT_EQ(a.learner->serialize(buf.data(), buf.size()), buf.size());
  EXPECT_EQ(a.learner->serialize(buf.data(), buf.size() - 1), 0u);

  Rig b(ex::LearnedMean::Linear);
  std::vector<std::uint8_t> bad = buf;
  bad[bad.size() / 3] ^= 0x40;
  EXPECT_NE(b.learner->deserialize(bad.data(), bad.size()), ogpoe::Status::Ok);
  EXPECT_EQ(b.learner->experts(), 0) << "all-or-nothing";
  EXPECT_NE(b.learner->deserialize(buf.data(), buf.size() - 1), ogpoe::Status::Ok);
  ASSERT_EQ(b.learner->deserialize(buf.data(), buf.size()), ogpoe::Status::Ok);
  EXPECT_EQ(b.learner->experts(), a.learner->experts());
  const Data probe = samples(5, 8);
  for (int i = 0; i < probe.n; ++i) {
    const double* x = probe.X.data() + 6 * i;
    const auto la = a.learner->learned().predict(x), lb = b.learner->learned().predict(x);
    const auto ha = a.learner->hybrid().predict(x), hb = b.learner->hybrid().predict(x);
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(la.mean(k), lb.mean(k)) << "the learned prior mean is restored too";
      EXPECT_NEAR(ha.mean(k), hb.mean(k), 1e-6);
    }
  }
}

// The library default (--config default): both models own a reservoir-fit workspace, fit theta
// inside add_batch at W = 300 samples and build the global expert; a checkpoint carries all of it
// and the restored learner goes on learning exactly as the original.
TEST(CtrLearner, LibraryDefaultCheckpointRoundTripAndContinuedLearning) {
  Rig a(ex::LearnedMean::Constant, true);
  a.train(samples(50, 16), samples(300, 17));
  ASSERT_TRUE(a.learner->learned().hyperparameters_frozen()) << "the first fit is at 300 samples";
  ASSERT_TRUE(a.learner->learned().global_expert().active());
  ASSERT_TRUE(a.learner->hybrid().global_expert().active());
  std::vector<std::uint8_t> buf(a.learner->serialized_size());
  ASSERT_EQ(a.learner->serialize(buf.data(), buf.size()), buf.size());
  Rig b(ex::LearnedMean::Constant, true);
  ASSERT_EQ(b.learner->deserialize(buf.data(), buf.size()), ogpoe::Status::Ok);
  EXPECT_EQ(b.learner->experts(), a.learner->experts());
  // 260 more: past the global rebuild (every 75) and the refit at 600 samples, after the restore.
  const Data more = samples(260, 18), probe = samples(5, 19);
  const double sn2_before = a.learner->learned().shared_hyperparameters().log_sn2;
  for (int i = 0; i < more.n; ++i)
    for (Rig* r : {&a, &b})
      ASSERT_EQ(r->learner->add_batch(more.X.data() + 6 * i, more.Y.data() + 3 * i, 1),
                ogpoe::Status::Ok);
  for (int i = 0; i < probe.n; ++i) {
    const double* x = probe.X.data() + 6 * i;
    const auto la = a.learner->learned().predict(x), lb = b.learner->learned().predict(x);
    const auto ha = a.learner->hybrid().predict(x), hb = b.learner->hybrid().predict(x);
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(la.mean(k), lb.mean(k));
      EXPECT_NEAR(ha.mean(k), hb.mean(k), 1e-6);  // the Cosserat mean's warm starts differ
    }
    EXPECT_DOUBLE_EQ(la.variance(), lb.variance());
  }
  const auto& ta = a.learner->learned().shared_hyperparameters();
  EXPECT_NE(ta.log_sn2, sn2_before) << "a refit after the restore";
  EXPECT_EQ(ta.log_sn2, b.learner->learned().shared_hyperparameters().log_sn2);
  EXPECT_EQ(a.learner->learned_failures(), 0);
  EXPECT_EQ(a.learner->hybrid_failures(), 0);
}
