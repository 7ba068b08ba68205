// The direct (model-only) driver, the cross-check of the runtime driver (test_ctr_runtime.cpp):
// short versions of both CTR experiments (ogpoe-ctr-experiments --direct --quick): 50 near-home
// samples + a 200-point workspace trajectory twice, and a 90-point triangle twice with the obstacle
// on the first pass. Bounds are the measured values of this configuration (docs/results/ctr.md)
// with margin (measured, 20 iterations per update, noise variance in [0.0768, 0.09] mm^2, lib/
// dfa87ae: free space pass 2 vs true learned 0.26, hybrid 0.17, analytical 4.78 mm, K 5; triangle
// learned 1.10, hybrid 1.10 mm vs measured, recovery after the removal 25 / 23 steps). The
// simulation is deterministic, so a change beyond them is a behaviour change.
#include <gtest/gtest.h>

#include "ctr_experiments.hpp"

namespace ex = ogpoe::ctr::experiments;

namespace {

ex::ExperimentOptions quick() {
  ex::ExperimentOptions o;
  o.workspace_points = ex::kQuickWorkspacePoints;
  o.triangle_points_per_edge = ex::kQuickTrianglePointsPerEdge;
  return o;
}

constexpr int kAnalytical = 0, kLearned = 1, kHybrid = 2;

}  // namespace

TEST(CtrExperiments, FreeSpaceLearnsBelowTheAnalyticalError) {
  const ex::Result r = ex::run_free_space(quick());
  ASSERT_EQ(r.steps.size(), 2u * ex::kQuickWorkspacePoints);
  EXPECT_EQ(r.failed_solves, 0);
  EXPECT_EQ(r.failed_updates, 0);
  // The analytical model does not learn: its error is the true robot's calibrated band.
  const ex::ErrorStats ana = ex::pass_stats(r, kAnalytical, -1, true);
  EXPECT_GT(ana.mean, 4.3);
  EXPECT_LT(ana.mean, 5.3);
  // Second pass: both GP models have seen the path once.
  const ex::ErrorStats gp2 = ex::pass_stats(r, kLearned, 1, true);
  const ex::ErrorStats hy2 = ex::pass_stats(r, kHybrid, 1, true);
  EXPECT_LT(gp2.mean, 0.55);
  EXPECT_LT(hy2.mean, 0.4);
  EXPECT_LT(hy2.mean, ana.mean);
  // Learning helps: the second pass is better than the first for the learned model.
  EXPECT_LT(gp2.mean, ex::pass_stats(r, kLearned, 0, true).mean);
  // Errors against the measurement include the EM noise (0.48 mm RMS) on top.
  EXPECT_GT(ex::pass_stats(r, kHybrid, 1, false).mean, hy2.mean);
  const int k = r.steps.back().experts_learned;
  EXPECT_GE(k, 2);
  EXPECT_LE(k, 12);
}

TEST(CtrExperiments, DynamicLoadContactAndUnlearning) {
  const ex::Result r = ex::run_dynamic_load(quick());
  const int n = 3 * ex::kQuickTrianglePointsPerEdge;
  ASSERT_EQ(r.steps.size(), 2u * static_cast<unsigned>(n));
  EXPECT_EQ(r.failed_solves, 0);
  EXPECT_EQ(r.failed_updates, 0);
  int first_contact = -1, contacts_pass2 = 0;
  for (int i = 0; i < 2 * n; ++i) {
    const ex::StepRecord& s = r.steps[static_cast<std::size_t>(i)];
    if (s.in_contact && s.pass == 0 && first_contact < 0) first_contact = i;
    if (s.in_contact && s.pass == 1) ++contacts_pass2;
  }
  ASSERT_GE(first_contact, 0) << "the obstacle is never touched";
  EXPECT_EQ(contacts_pass2, 0) << "the obstacle is removed for pass 2";
  // Contact deflects the tip: the analytical model's worst error is on the loaded pass.
  EXPECT_GT(ex::pass_stats(r, kAnalytical, 0, true).max,
            ex::pass_stats(r, kAnalytical, 1, true).max + 3.0);
  const ex::ErrorStats hy = ex::pass_stats(r, kHybrid, -1, false);
  const ex::ErrorStats gp = ex::pass_stats(r, kLearned, -1, false);
  EXPECT_LT(hy.mean, 1.7);
  EXPECT_LT(gp.mean, 1.7);
  EXPECT_LT(hy.mean, ex::pass_stats(r, kAnalytical, -1, false).mean);
  // Un-learning: after the removal both GP models come back below 1.5 mm (measured 25 and 23
  // steps).
  for (int m : {kLearned, kHybrid}) {
    const int rec = ex::recovery_steps(r, m, first_contact + n, 1.5);
    EXPECT_GE(rec, 0) << ex::kModelNames[m];
    EXPECT_LE(rec, 40) << ex::kModelNames[m];
  }
}

// The library's default configuration (--config default: OgpoeConfig{} with the rig's input
// scaling and noise bounds; docs/results/ctr.md, "The library default on the CTR"). Measured
// 2026-12-24 on this quick version: pass 2 vs true learned 0.48 mm, hybrid 0.22 mm, pass 1 learned
// 8.1 mm (the start theta until the first reservoir fit at 300 samples), K 33 / 46.
TEST(CtrExperiments, LibraryDefaultLearnsFreeSpace) {
  ex::ExperimentOptions o = quick();
  o.library_default = true;
  const ex::Result r = ex::run_free_space(o);
  ASSERT_EQ(r.steps.size(), 2u * ex::kQuickWorkspacePoints);
  EXPECT_EQ(r.failed_updates, 0);
  const ex::ErrorStats ana = ex::pass_stats(r, kAnalytical, -1, true);
  const ex::ErrorStats gp2 = ex::pass_stats(r, kLearned, 1, true);
  const ex::ErrorStats hy2 = ex::pass_stats(r, kHybrid, 1, true);
  EXPECT_LT(gp2.mean, 0.7);
  EXPECT_LT(hy2.mean, 0.35);
  EXPECT_LT(gp2.mean, ex::pass_stats(r, kLearned, 0, true).mean);
  EXPECT_LT(hy2.mean, ana.mean);
  EXPECT_LE(r.steps.back().experts_learned, 64);
}
