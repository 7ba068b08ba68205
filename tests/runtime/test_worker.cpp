// The training worker's hand-off policy: what it publishes after each kind of add_batch outcome.
// A model that changed, even partly (Status::PartialUpdate: some experts failed and kept their
// old posterior), is published; a model that did not change is not; every non-Ok outcome counts
// as a training failure. Before issue 15 a partial update was not published, so one persistently
// failing expert froze the RT loop's model for ever.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <new>
#include <string>

#include "ogpoe/runtime/checkpoint.hpp"
#include "ogpoe/runtime/clock.hpp"
#include "ogpoe/runtime/loopback_plant.hpp"
#include "ogpoe/runtime/rls_learner.hpp"
#include "ogpoe/runtime/runtime.hpp"
#include "ogpoe/runtime/worker.hpp"
#include "runtime_fixture.hpp"
#include "scratch_paths.hpp"

namespace ogpoe::runtime {
namespace {

/// An RLS learner whose add_batch outcome is scripted: Ok and PartialUpdate learn the batch,
/// any other status changes nothing.
class ScriptedLearner : public RlsLearner<6, 3> {
 public:
  Status add_batch(const double* x, const double* y, int n) noexcept {
    if (!model_changed(next)) return next;
    const Status s = RlsLearner<6, 3>::add_batch(x, y, n);
    return s == Status::Ok ? next : s;
  }
  /// Checkpoint serialisation that throws, as a failed allocation in a learner would.
  std::size_t serialized_size() const {
    if (throw_on_serialize) throw std::bad_alloc();
    return RlsLearner<6, 3>::serialized_size();
  }
  Status next = Status::Ok;
  bool throw_on_serialize = false;
};

struct Rig {
  explicit Rig(CheckpointStore* store = nullptr) : worker(make_worker(store)) {}
  ScriptedLearner learner;
  SampleRing samples;
  SnapshotBuffer<ScriptedLearner::Snapshot> snapshots;
  RuntimeStatus status;
  MonotonicClock clock;
  TrainingWorker<ScriptedLearner> worker;
  TrainingWorker<ScriptedLearner> make_worker(CheckpointStore* store) {
    WorkerConfig c;
    c.n_init = 1;
    c.n_new = 1;
    return TrainingWorker<ScriptedLearner>(learner, samples, snapshots, status, clock, c, store);
  }
  /// Feeds one sample and lets the worker train on it.
  void feed(double v) {
    Sample s{};
    for (int d = 0; d < 6; ++d) s.x[d] = v + 0.1 * d;
    for (int r = 0; r < 3; ++r) s.y[r] = 2.0 * v - r;
    samples.push(s);
    ASSERT_EQ(worker.step(), 1);
  }
  std::uint64_t published_version() {
    const auto* s = snapshots.acquire();  // as the RT loop does
    return s == nullptr ? 0 : s->version;
  }
};

TEST(TrainingWorker, PublishesAPartialUpdateAndCountsItAsAFailure) {
  Rig rig;
  rig.feed(0.1);
  EXPECT_EQ(rig.published_version(), 1u);
  rig.learner.next = Status::PartialUpdate;
  for (int i = 0; i < 5; ++i) rig.feed(0.2 + 0.1 * i);
  EXPECT_EQ(rig.published_version(), 6u) << "every partly learned batch reaches the RT loop";
  EXPECT_EQ(rig.status.train_failures.load(), 5u);
  EXPECT_EQ(rig.status.batches.load(), 6u);
}

TEST(TrainingWorker, AFailureThatChangedNothingKeepsThePublishedModel) {
  Rig rig;
  rig.feed(0.1);
  rig.learner.next = Status::OptimizerFailed;
  rig.feed(0.2);
  rig.learner.next = Status::NonFiniteInput;
  rig.feed(0.3);
  EXPECT_EQ(rig.published_version(), 1u);
  EXPECT_EQ(rig.snapshots.published(), 1u) << "nothing new was published";
  EXPECT_EQ(rig.status.train_failures.load(), 2u);
  rig.learner.next = Status::Ok;
  rig.feed(0.4);
  EXPECT_EQ(rig.published_version(), 2u);
}

// Issue 15, item 8: batches above the learner's capacity are refused by Runtime::init (they
// passed the configuration check and failed on every batch at run time).
struct CappedLearner : RlsLearner<6, 3, 64> {
  static constexpr int kMaxBatch = 30;
};

TEST(Runtime, RefusesBatchesAboveTheLearnersCapacity) {
  static_assert(learner_max_batch<CappedLearner>() == 30);
  static_assert(learner_max_batch<RlsLearner<6, 3, 64>>() == 0, "no limit declared");
  for (const int n_init : {20, 31}) {
    RuntimeConfig cfg = test::test_config();
    cfg.n_init = n_init;
    SimulatedClock clock(0);
    const double home[8] = {};
    LoopbackPlant plant(clock, 6, home);
    CappedLearner learner;
    test::FollowApp app;
    Runtime<CappedLearner> runtime(cfg, learner, plant, app, [](const std::string&) {});
    std::string err;
    EXPECT_EQ(runtime.init(err), n_init <= 30) << err;
    if (n_init > 30) {
      EXPECT_NE(err.find("batch capacity (30)"), std::string::npos) << err;
    }
  }
}

// Issue 15, item 4: a checkpoint that throws (std::bad_alloc) is a counted failure on the
// trainer thread, not a std::terminate of the process.
TEST(TrainingWorker, ACheckpointThatThrowsIsACountedFailure) {
  const std::string dir = ::ogpoe::test::scratch_path("ogpoe_worker_ckpt");
  CheckpointStore store(dir, 2);
  ASSERT_TRUE(store.prepare());
  Rig rig(&store);
  rig.feed(0.1);
  rig.learner.throw_on_serialize = true;
  EXPECT_FALSE(rig.worker.checkpoint());
  EXPECT_EQ(rig.status.checkpoint_failures.load(), 1u);
  EXPECT_TRUE(store.list().empty());
  rig.learner.throw_on_serialize = false;
  EXPECT_TRUE(rig.worker.checkpoint());
  EXPECT_EQ(store.list().size(), 1u);
}

// Issue 15, item 8: idle sleeps of a second or more made nanosleep fail (tv_nsec >= 1e9) and the
// trainer spin; the sleep is now a valid timespec, clamped to [0, 1 s].
TEST(TrainingWorker, IdleSleepIsAlwaysAValidTimespec) {
  using W = TrainingWorker<ScriptedLearner>;
  const timespec a = W::idle_sleep(200000);
  EXPECT_EQ(a.tv_sec, 0);
  EXPECT_EQ(a.tv_nsec, 200000);
  const timespec b = W::idle_sleep(2500000000LL);
  EXPECT_EQ(b.tv_sec, 1);
  EXPECT_EQ(b.tv_nsec, 0);
  const timespec c = W::idle_sleep(999999999LL);
  EXPECT_EQ(c.tv_sec, 0);
  EXPECT_EQ(c.tv_nsec, 999999999L);
  const timespec d = W::idle_sleep(-5);
  EXPECT_EQ(d.tv_sec, 0);
  EXPECT_EQ(d.tv_nsec, 0);
}

}  // namespace
}  // namespace ogpoe::runtime
