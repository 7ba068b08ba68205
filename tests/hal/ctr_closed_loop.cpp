// Host-side closed loop through every simulated layer: CiA 402 master -> in-process CAN ->
// six simulated drives -> sim/ctr TrueRobot -> simulated EM tracker -> in-process serial ->
// NDI client. Commands the Rucker 2010 home configuration and checks that the tracker reports
// the robot's tip there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cia402_fixture.hpp"
#include "ogpoe/ctr/design.hpp"
#include "ogpoe/hal/ndi/tracker_client.hpp"
#include "ogpoe/hal/sim_serial.hpp"
#include "ogpoe/sim/ctr_tip_source.hpp"

namespace co = ogpoe::hal::canopen;
namespace ctr = ogpoe::ctr;

TEST(CtrClosedLoop, JointCommandsOverCanMoveTheTipTheTrackerSees) {
  ogpoe::test::Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  static ctr::TrueRobot robot(ctr::rucker2010_design(), ctr::default_true_robot_params());
  ogpoe::sim::CtrTipSource tip(rig.drives, robot);
  ogpoe::hal::SimSerialLink link(rig.clock, 115200);
  ogpoe::sim::SimNdiTracker tracker;
  tracker.init(link.b(), tip, ogpoe::sim::TrackerParams{});
  ogpoe::hal::ndi::NdiTrackerClient client;
  client.init(link.a(), rig.clock, ogpoe::hal::ndi::TrackerConfig{});
  client.start();

  const ctr::JointVector home = ctr::rucker2010_home();
  // `start`: the translations 20 mm more extended than home.
  ctr::JointVector start = home;
  for (int j = 0; j < 3; ++j) start(j) = std::fmin(0.0, home(j) + 0.02);
  ogpoe::hal::ndi::TrackerSample s;
  double first_tip[3] = {};
  bool have_first = false;
  double sum[3] = {};
  double truth_sum[3] = {};
  int n = 0;
  for (int k = 0; k < 3500; ++k) {
    // 0..1 s: from the drives' power-on position (all zero) to `start` (0.27 m/s, within the
    // drives' 2e6 counts/s = 0.49 m/s slew limit); 1..2 s: start -> home; then hold.
    for (std::size_t j = 0; j < 6; ++j) {
      const Eigen::Index e = static_cast<Eigen::Index>(j);
      double q = home(e);
      if (k < 1000) {
        q = start(e) * (k / 1000.0);
      } else if (k < 2000) {
        q = start(e) + (home(e) - start(e)) * ((k - 1000) / 1000.0);
      }
      rig.master.set_target(j, q);
    }
    rig.step();
    client.poll();
    tracker.poll(rig.clock.now_ns());
    ASSERT_TRUE(rig.master.running())
        << co::to_string(rig.master.fault().cause) << " joint " << rig.master.fault().joint
        << " emcy " << co::emcy_text(rig.master.fault().emcy_code) << " at k=" << k << " pos "
        << rig.drives.drive(0).position_counts() << " tgt " << rig.drives.drive(0).target_counts();
    if (client.take_sample(s) && s.valid) {
      if (!have_first && k > 1000 && k < 1100) {
        for (int i = 0; i < 3; ++i) first_tip[i] = s.position_m[i];
        have_first = true;
      }
      if (k >= 2500) {
        for (int i = 0; i < 3; ++i) {
          sum[i] += s.position_m[i];
          truth_sum[i] += tracker.true_position_m()[i];
        }
        ++n;
      }
    }
  }
  ASSERT_TRUE(client.tracking());
  ASSERT_GE(n, 35);
  for (std::size_t j = 0; j < 6; ++j)
    EXPECT_NEAR(tip.last_joints()(static_cast<Eigen::Index>(j)), home(static_cast<Eigen::Index>(j)),
                2.0 / rig.master.scale(j).counts_per_unit)
        << "drive " << j << " delivered the commanded home joint";
  double moved2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    // Mean of ~40 samples with 0.28 mm per-axis noise: within 0.25 mm of the true tip.
    EXPECT_NEAR(sum[i] / n, truth_sum[i] / n, 0.25e-3) << "axis " << i;
    moved2 += (sum[i] / n - first_tip[i]) * (sum[i] / n - first_tip[i]);
  }
  std::printf("closed loop: %d samples, tip moved %.2f mm, mean error %.3f/%.3f/%.3f mm\n", n,
              1e3 * std::sqrt(moved2), 1e3 * (sum[0] / n - truth_sum[0] / n),
              1e3 * (sum[1] / n - truth_sum[1] / n), 1e3 * (sum[2] / n - truth_sum[2] / n));
  ASSERT_TRUE(have_first);
  EXPECT_GT(std::sqrt(moved2), 0.005) << "the tip moved with the 20 mm joint ramp";
}
