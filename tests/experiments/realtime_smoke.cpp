// The CTR free-space experiment through the runtime in real time (--realtime): RT loop, trainer
// and simulated-device threads at 1 kHz wall clock, a short piece of the trajectory (one pass of
// its first 30 points after the 50 initialisation samples, ~5 s). Checks that the threaded
// wiring completes and learns; timing (missed periods) depends on the machine and is only
// reported. Worth running under ThreadSanitizer (-DOGPOE_SANITIZE=thread): the RT thread, the
// worker and the simulation thread share the HAL links, the snapshot triple buffer and the
// obstacle request.
#include <gtest/gtest.h>

#include <cstdio>

#include "ctr_runtime.hpp"

namespace ex = ogpoe::ctr::experiments;

TEST(CtrRealtime, ShortFreeSpaceRunThroughTheThreadedRuntime) {
  ex::ExperimentOptions o;
  o.realtime = true;
  o.passes = 1;
  o.points_limit = 30;
  const ex::Result r = ex::run_free_space_runtime(o);
  const ex::RuntimeMetrics& m = r.runtime;
  ASSERT_TRUE(m.used);
  EXPECT_TRUE(m.realtime);
  EXPECT_EQ(m.stop_reason, "end of run") << m.rt_setup;
  ASSERT_EQ(r.steps.size(), 30u);
  EXPECT_EQ(m.init_samples, 50u);
  EXPECT_EQ(m.batches, 31u);
  EXPECT_EQ(m.train_failures, 0u);
  EXPECT_EQ(m.io_errors, 0u);
  EXPECT_EQ(m.stale_points, 0u) << "a model update took longer than the 2 s wait";
  EXPECT_EQ(r.failed_solves, 0);
  EXPECT_GT(m.predictions, 1000u);
  // The learned models beat the analytical one over these 30 points (measured in Release:
  // analytical ~4.3, learned ~1, hybrid ~0.6 mm; the first point is the unseen-workspace jump).
  const double ana = ex::pass_stats(r, 0, -1, false).mean;
  EXPECT_LT(ex::pass_stats(r, 2, -1, false).mean, ana);
  std::printf(
      "real time: %s, %.1f s, %llu missed periods, wake-up max %.0f us, update median %.2f "
      "ms, errors analytical %.2f learned %.2f hybrid %.2f mm\n",
      m.fifo ? "SCHED_FIFO" : "SCHED_OTHER", m.duration_s,
      static_cast<unsigned long long>(m.overruns), m.wake_latency_us.max,
      m.learned_update_ms.median, ana, ex::pass_stats(r, 1, -1, false).mean,
      ex::pass_stats(r, 2, -1, false).mean);
}
