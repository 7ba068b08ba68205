// The full-length CTR experiments through the runtime (the default run of ogpoe-ctr-experiments,
// lock-step, ~8 s together): the paper's targets and the un-learning after the obstacle's removal.
// Bounds are the measured values (docs/results/ctr.md: lock-step, default options, lib/ dfa87ae)
// with margin. Lock-step runs are deterministic, but rounding-level changes in lib/ move the load
// errors by up to ~0.1-0.2 mm (across tracker-noise seeds: hybrid 0.65-0.78, learned 0.69-0.80
// mm), so the load bounds sit above the paper's values (0.72 / 0.75) and below the previous
// configuration's (library noise bounds: 1.03 / 1.06 mm, 3.8 mm in the former contact region).
// Measured (default seed): free space learned 0.63, hybrid 0.51 mm; dynamic load learned 0.69,
// hybrid 0.70 mm, pass 2 over the former contact region learned 1.16, hybrid 1.49 mm, elsewhere
// 0.50-0.67 mm.
#include <gtest/gtest.h>

#include "ctr_runtime.hpp"

namespace ex = ogpoe::ctr::experiments;

namespace {

constexpr int kLearned = 1, kHybrid = 2;

// Mean error vs measured of one model over steps [from, to).
double segment_mean(const ex::Result& r, int model, int from, int to) {
  double sum = 0.0;
  for (int i = from; i < to; ++i)
    sum += r.steps[static_cast<std::size_t>(i)].error_measured_mm[model];
  return to > from ? sum / (to - from) : 0.0;
}

}  // namespace

TEST(CtrFull, FreeSpaceAtOrBelowThePaper) {
  const ex::ExperimentOptions o;
  const ex::Result r = ex::run_free_space_runtime(o);
  ASSERT_EQ(r.steps.size(), static_cast<std::size_t>(o.passes * o.workspace_points));
  EXPECT_EQ(r.runtime.stop_reason, "end of run");
  EXPECT_EQ(r.failed_updates, 0);
  // The paper: learned 0.79 +- 0.48, hybrid 0.58 +- 0.4 mm (vs measured).
  EXPECT_LT(ex::pass_stats(r, kLearned, -1, false).mean, 0.79);
  EXPECT_LT(ex::pass_stats(r, kHybrid, -1, false).mean, 0.58);
}

TEST(CtrFull, DynamicLoadUnlearnsTheObstacle) {
  const ex::ExperimentOptions o;
  const ex::Result r = ex::run_dynamic_load_runtime(o);
  const int n = 3 * o.triangle_points_per_edge;
  ASSERT_EQ(r.steps.size(), static_cast<std::size_t>(2 * n));
  EXPECT_EQ(r.runtime.stop_reason, "end of run");
  EXPECT_EQ(r.failed_updates, 0);
  int on = -1, off = -1;
  for (int i = 0; i < n; ++i) {
    const bool c = r.steps[static_cast<std::size_t>(i)].in_contact;
    if (c && on < 0) on = i;
    if (!c && on >= 0 && off < 0) off = i;
  }
  ASSERT_GE(on, 0) << "the obstacle is never touched";
  ASSERT_GT(off, on);
  for (int m : {kLearned, kHybrid}) {
    EXPECT_LT(ex::pass_stats(r, m, -1, false).mean, 0.85) << ex::kModelNames[m];
    // The un-learning: pass 2 over the former contact region.
    EXPECT_LT(segment_mean(r, m, n + on, n + off), 2.5) << ex::kModelNames[m];
    // Away from the contact the error stays at the tracker-noise level (~0.5 mm).
    EXPECT_LT(segment_mean(r, m, 0, on), 0.8) << ex::kModelNames[m];
    EXPECT_LT(segment_mean(r, m, n + off, 2 * n), 0.8) << ex::kModelNames[m];
  }
}
