// The NDI tracker client against the simulated Aurora-like tracker over the in-process serial
// link: bring-up, sample stream, noise level, missing tool, out of volume, dropouts, corrupted
// bytes, garbage, timeouts, an ERROR reply.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "ogpoe/hal/ndi/tracker_client.hpp"
#include "ogpoe/hal/null.hpp"
#include "ogpoe/hal/sim_serial.hpp"
#include "ogpoe/sim/ndi_tracker.hpp"

namespace ndi = ogpoe::hal::ndi;
namespace hal = ogpoe::hal;
namespace sim = ogpoe::sim;

namespace {
struct TrackerRig {
  hal::ManualClock clock{5000000000ULL};
  hal::SimSerialLink link{clock, 115200};
  sim::FixedTip tip{0.01, -0.02, 0.05};
  sim::SimNdiTracker tracker;
  ndi::NdiTrackerClient client;
  ndi::TrackerConfig config{};
  sim::TrackerParams params{};

  void init() {
    tracker.init(link.b(), tip, params);
    client.init(link.a(), clock, config);
  }
  void step(std::uint64_t dt_ns = 1000000) {
    client.poll();
    tracker.poll(clock.now_ns());
    clock.advance_ns(dt_ns);
  }
  bool run_until_tracking(int n = 1000) {
    client.start();
    for (int i = 0; i < n && !client.tracking(); ++i) step();
    return client.tracking();
  }
};
}  // namespace

TEST(NdiTracker, BringUpAndStream) {
  TrackerRig rig;
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking()) << ndi::to_string(rig.client.state());
  EXPECT_EQ(rig.client.tool_count(), 1u);
  EXPECT_EQ(rig.client.handle(0), 0x0A);
  EXPECT_TRUE(rig.tracker.tracking());
  EXPECT_EQ(rig.tracker.bad_crc_commands(), 0u);
  int samples = 0;
  std::uint32_t last_frame = 0;
  for (int i = 0; i < 1000; ++i) {  // 1 s at 1 kHz polling: 40 tracker frames
    rig.step();
    ndi::TrackerSample s;
    if (rig.client.take_sample(s)) {
      ++samples;
      EXPECT_TRUE(s.valid);
      EXPECT_GT(s.frame_number, last_frame) << "each delivered sample is a new frame";
      last_frame = s.frame_number;
      EXPECT_NEAR(s.position_m[0], 0.01, 0.003);
      EXPECT_NEAR(s.position_m[2], 0.05 - 0.3, 0.003);
      EXPECT_NEAR(s.rms_error_m, 0.3e-3, 1e-6);
      EXPECT_LE(s.timestamp_ns, rig.clock.now_ns());
    }
  }
  EXPECT_GE(samples, 38);
  EXPECT_LE(samples, 42);
  EXPECT_GT(rig.client.counters().stale_frames, 0u) << "polling at 1 kHz sees repeated frames";
  rig.client.stop();
  for (int i = 0; i < 50; ++i) rig.step();
  EXPECT_EQ(rig.client.state(), ndi::TrackerState::Idle);
  EXPECT_FALSE(rig.tracker.tracking());
}

// A restart of both ends mid-stream (ogpoe-robot re-opening a restarted tracker): the reply to a
// BX request sent before the restart is still on the line; the new bring-up skips it (counted)
// instead of failing on it, and tracks again.
TEST(NdiTracker, AStaleBxReplyDuringBringUpIsSkipped) {
  TrackerRig rig;
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking());
  // Mid-stream (the client polls BX as fast as the replies come, so one is always in flight):
  // the tracker answers it, then both ends start over before the client reads the answer.
  for (int i = 0; i < 100; ++i) rig.step();
  rig.client.poll();
  rig.tracker.poll(rig.clock.now_ns());
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking())
      << ndi::to_string(rig.client.state()) << " " << ndi::to_string(rig.client.error());
  EXPECT_GE(rig.client.counters().bad_replies, 1u) << "the stale reply was seen and skipped";
}

TEST(NdiTracker, NoiseMatchesTheAuroraSpec) {
  TrackerRig rig;
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking());
  const double truth[3] = {0.01, -0.02, -0.25};
  double sum_sq = 0.0;
  int n = 0;
  for (int i = 0; i < 2000 * 25; ++i) {  // 2000 frames at 40 Hz
    rig.step();
    ndi::TrackerSample s;
    if (rig.client.take_sample(s) && s.valid) {
      for (int k = 0; k < 3; ++k)
        sum_sq += (s.position_m[k] - truth[k]) * (s.position_m[k] - truth[k]);
      ++n;
    }
  }
  ASSERT_GT(n, 1900);
  const double rms_m = std::sqrt(sum_sq / n);
  // 0.48 mm 3-D RMS; with ~2000 samples the estimate is within a few percent.
  EXPECT_NEAR(rms_m, 0.48e-3, 0.03e-3);
}

TEST(NdiTracker, MissingToolAndOutOfVolume) {
  TrackerRig rig;
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking());
  rig.tip.set(0.0, 0.0, 0.5);  // z = +0.2 m in tracker frame: outside the cube volume
  ndi::TrackerSample s;
  bool got = false;
  for (int i = 0; i < 100 && !got; ++i) {
    rig.step();
    got = rig.client.take_sample(s) && s.frame_number > 1;
  }
  ASSERT_TRUE(got);
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(s.missing);
  EXPECT_TRUE(s.out_of_volume);
  EXPECT_GT(rig.client.counters().out_of_volume, 0u);
  EXPECT_TRUE(rig.client.tracking()) << "a missing tool is data, not an error";
}

TEST(NdiTracker, DropoutsAreReportedAsMissing) {
  TrackerRig rig;
  rig.params.dropout_probability = 0.2;
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking());
  int missing = 0;
  int valid = 0;
  for (int i = 0; i < 25 * 500; ++i) {
    rig.step();
    ndi::TrackerSample s;
    if (rig.client.take_sample(s)) (s.missing ? missing : valid)++;
  }
  const double frac = static_cast<double>(missing) / (missing + valid);
  EXPECT_NEAR(frac, 0.2, 0.05);
  EXPECT_FALSE(rig.client.latest().out_of_volume);
}

TEST(NdiTracker, CorruptedRepliesAreDroppedAndTrackingContinues) {
  TrackerRig rig;
  rig.config.reply_timeout_ms = 20;
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking());
  for (int i = 0; i < 100; ++i) rig.step();
  const auto before = rig.client.counters().samples;
  rig.tracker.corrupt_next_reply(10, 0x5A);  // inside the body: body CRC fails
  for (int i = 0; i < 300; ++i) rig.step();
  rig.tracker.corrupt_next_reply(3, 0x01);  // header length byte: header CRC fails
  for (int i = 0; i < 300; ++i) rig.step();
  EXPECT_EQ(rig.client.parser_counters().crc_errors, 2u);
  EXPECT_EQ(rig.client.counters().timeouts, 2u) << "each lost reply costs one timeout";
  EXPECT_GT(rig.client.counters().samples, before + 200);
  EXPECT_TRUE(rig.client.tracking());
}

TEST(NdiTracker, GarbageOnTheLineIsSkipped) {
  TrackerRig rig;
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking());
  for (int k = 0; k < 20; ++k) {
    rig.tracker.inject_garbage(37);
    for (int i = 0; i < 30; ++i) rig.step();
  }
  EXPECT_GT(rig.client.parser_counters().garbage_bytes, 500u);
  EXPECT_TRUE(rig.client.tracking());
  for (int i = 0; i < 50; ++i) rig.step();
  EXPECT_TRUE(rig.client.latest().valid);
  EXPECT_GT(rig.client.counters().samples, 300u);
}

TEST(NdiTracker, TimeoutsThenGiveUp) {
  TrackerRig rig;
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking());
  rig.tracker.set_unresponsive(true);
  for (int i = 0; i < 200 * 12; ++i) rig.step();
  EXPECT_EQ(rig.client.state(), ndi::TrackerState::Error);
  EXPECT_EQ(rig.client.error(), ndi::TrackerError::Timeout);
  EXPECT_EQ(rig.client.counters().timeouts, rig.config.max_tracking_timeouts);
  // Restart once the tracker answers again.
  rig.tracker.set_unresponsive(false);
  EXPECT_TRUE(rig.run_until_tracking());
}

TEST(NdiTracker, SilentTrackerFailsBringUpAfterRetries) {
  TrackerRig rig;
  rig.init();
  rig.tracker.set_unresponsive(true);
  EXPECT_FALSE(rig.run_until_tracking(2000));
  EXPECT_EQ(rig.client.error(), ndi::TrackerError::Timeout);
  EXPECT_EQ(rig.client.counters().retries, rig.config.max_retries);
}

TEST(NdiTracker, ErrorReplyIsReportedWithItsCode) {
  TrackerRig rig;
  rig.init();
  rig.client.start();
  for (int i = 0; i < 200 && rig.client.state() == ndi::TrackerState::Initialising; ++i) rig.step();
  ASSERT_EQ(rig.client.state(), ndi::TrackerState::Searching);
  rig.link.corrupt_next_byte(rig.link.a(), 0x20);  // the next command (PINIT) garbled: ERROR01
  for (int i = 0; i < 200 && rig.client.state() != ndi::TrackerState::Error; ++i) rig.step();
  EXPECT_FALSE(rig.client.tracking());
  EXPECT_EQ(rig.client.error(), ndi::TrackerError::ErrorReply);
  EXPECT_EQ(rig.client.error_code(), 0x01);
}

// INIT, the first command after a (re)connect, answered with ERROR (here: the command garbled on
// the line) is sent again within the retry budget, and the bring-up goes on.
TEST(NdiTracker, AnErrorToInitIsRetried) {
  TrackerRig rig;
  rig.init();
  rig.link.corrupt_next_byte(rig.link.a(), 0x20);  // "INIT" -> "iNIT": tracker says ERROR01
  EXPECT_TRUE(rig.run_until_tracking(1000)) << ndi::to_string(rig.client.error());
  EXPECT_GE(rig.client.counters().error_replies, 1u);
  EXPECT_GE(rig.client.counters().retries, 1u);
}

TEST(NdiTracker, CommandCrcIsChecked) {
  TrackerRig rig;
  // A command whose CRC digit was corrupted in flight: the tracker answers ERROR04 (bad CRC).
  hal::SimSerialLink link2{rig.clock, 115200};
  sim::SimNdiTracker t2;
  t2.init(link2.b(), rig.tip, rig.params);
  std::uint8_t cmd[32];
  std::size_t n = ndi::encode_command("INIT", "", cmd, sizeof(cmd));
  cmd[n - 2] ^= 0x01;
  std::size_t w = 0;
  link2.a().write(cmd, n, w);
  t2.poll(0);
  std::uint8_t buf[64];
  hal::SerialChunk c;
  ASSERT_EQ(link2.a().read(buf, sizeof(buf), c), hal::IoStatus::Ok);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(buf), c.bytes - 5), "ERROR04");
  EXPECT_EQ(t2.bad_crc_commands(), 1u);
}

TEST(NdiTracker, PollDoesNotAllocate) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  TrackerRig rig;
  rig.init();
  ASSERT_TRUE(rig.run_until_tracking());
  ogpoe::test::AllocationScope scope;
  for (int i = 0; i < 500; ++i) rig.step();
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(rig.client.counters().samples, 10u);
}
