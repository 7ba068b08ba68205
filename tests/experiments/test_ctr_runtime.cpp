// Short versions of both CTR experiments through the runtime (ogpoe-ctr-experiments --quick):
// RT loop, training worker, snapshot triple buffer, HalRobotIo over the simulated CiA 402 drives
// and NDI tracker, lock-step simulated time. Bounds are this configuration's measured values
// (docs/results/ctr.md) with margin; lock-step runs are deterministic, so a change beyond them is
// a behaviour change. Measured (quick, lock-step, 20 iterations per update, noise variance in
// [0.0768, 0.09] mm^2, lib/ dfa87ae): free space analytical 4.78, learned pass 2 vs true 0.24,
// hybrid pass 2 vs true 0.18, learned / hybrid all vs measured 0.73 / 0.56 mm, K 5; triangle
// learned 1.10, hybrid 1.05 mm vs measured, recovery after the removal 25 / 24 steps.
#include <gtest/gtest.h>

#include <cmath>

#include "ctr_runtime.hpp"

namespace ex = ogpoe::ctr::experiments;

namespace {

ex::ExperimentOptions quick() {
  ex::ExperimentOptions o;
  o.workspace_points = ex::kQuickWorkspacePoints;
  o.triangle_points_per_edge = ex::kQuickTrianglePointsPerEdge;
  return o;
}

constexpr int kAnalytical = 0, kLearned = 1, kHybrid = 2;

// What every run through the runtime must show, whatever the errors.
void expect_clean_run(const ex::Result& r, std::size_t points) {
  const ex::RuntimeMetrics& m = r.runtime;
  ASSERT_TRUE(m.used);
  EXPECT_EQ(m.stop_reason, "end of run");
  ASSERT_EQ(r.steps.size(), points);
  EXPECT_EQ(m.init_samples, 50u) << "the runtime's initialisation collects N_init samples";
  EXPECT_EQ(m.batches, 1u + points) << "one init batch, then one update per measurement";
  EXPECT_EQ(m.train_failures, 0u);
  EXPECT_EQ(m.samples_dropped, 0u);
  EXPECT_EQ(m.io_errors, 0u);
  EXPECT_EQ(m.rejected_targets, 0u);
  EXPECT_EQ(m.stale_points, 0u) << "every prediction used the model with the last sample";
  EXPECT_EQ(m.overruns, 0u);
  EXPECT_EQ(r.failed_solves, 0);
  EXPECT_EQ(r.failed_updates, 0);
  // Lock-step: the worker trains before the next tick, so each update is seen one cycle later.
  EXPECT_EQ(m.model_wait_ms.max, 1.0);
  // Both GP models predict in every learning-state cycle: 1 kHz.
  EXPECT_GT(m.learning_ticks, 10 * points);
  EXPECT_EQ(m.predictions, m.learning_ticks);
  EXPECT_EQ(m.learned_update_ms.count, static_cast<long>(points));
  // The measurement is the true tip plus the tracker's 0.48 mm RMS noise (3-D): mean |noise|
  // ~0.44 mm. This also checks that each sample is matched with its own tracker frame's truth.
  double noise = 0.0;
  for (const ex::StepRecord& s : r.steps) {
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(s.measured_mm[k] - s.true_mm[k], 2);
    noise += std::sqrt(d2);
  }
  noise /= static_cast<double>(r.steps.size());
  EXPECT_GT(noise, 0.35);
  EXPECT_LT(noise, 0.55);
}

}  // namespace

TEST(CtrRuntime, FreeSpaceThroughTheRuntimeLearnsBelowTheAnalyticalError) {
  const ex::Result r = ex::run_free_space_runtime(quick());
  expect_clean_run(r, 2u * ex::kQuickWorkspacePoints);
  const ex::ErrorStats ana = ex::pass_stats(r, kAnalytical, -1, true);
  EXPECT_GT(ana.mean, 4.3);
  EXPECT_LT(ana.mean, 5.3);
  const ex::ErrorStats gp2 = ex::pass_stats(r, kLearned, 1, true);
  const ex::ErrorStats hy2 = ex::pass_stats(r, kHybrid, 1, true);
  EXPECT_LT(gp2.mean, 0.5);
  EXPECT_LT(hy2.mean, 0.4);
  EXPECT_LT(gp2.mean, ex::pass_stats(r, kLearned, 0, true).mean);
  EXPECT_LT(ex::pass_stats(r, kLearned, -1, false).mean, 1.1);
  EXPECT_LT(ex::pass_stats(r, kHybrid, -1, false).mean, 0.85);
  const int k = r.steps.back().experts_learned;
  EXPECT_GE(k, 2);
  EXPECT_LE(k, 12);
}

TEST(CtrRuntime, DynamicLoadThroughTheRuntimeContactAndUnlearning) {
  const ex::Result r = ex::run_dynamic_load_runtime(quick());
  const int n = 3 * ex::kQuickTrianglePointsPerEdge;
  expect_clean_run(r, 2u * static_cast<unsigned>(n));
  int first_contact = -1, contacts_pass2 = 0;
  for (int i = 0; i < 2 * n; ++i) {
    const ex::StepRecord& s = r.steps[static_cast<std::size_t>(i)];
    if (s.in_contact && s.pass == 0 && first_contact < 0) first_contact = i;
    if (s.in_contact && s.pass == 1) ++contacts_pass2;
  }
  ASSERT_GE(first_contact, 0) << "the obstacle is never touched";
  EXPECT_EQ(contacts_pass2, 0) << "the obstacle is removed for pass 2";
  EXPECT_GT(ex::pass_stats(r, kAnalytical, 0, true).max,
            ex::pass_stats(r, kAnalytical, 1, true).max + 3.0);
  const ex::ErrorStats hy = ex::pass_stats(r, kHybrid, -1, false);
  const ex::ErrorStats gp = ex::pass_stats(r, kLearned, -1, false);
  EXPECT_LT(hy.mean, 1.7);
  EXPECT_LT(gp.mean, 1.7);
  EXPECT_LT(hy.mean, ex::pass_stats(r, kAnalytical, -1, false).mean);
  for (int m : {kLearned, kHybrid}) {
    const int rec = ex::recovery_steps(r, m, first_contact + n, 1.5);
    EXPECT_GE(rec, 0) << ex::kModelNames[m];
    EXPECT_LE(rec, 40) << ex::kModelNames[m];
  }
}
