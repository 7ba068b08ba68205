// Robustness of the CiA 402 master: faults mid-motion, bus-off, silent nodes, SDO refusals,
// malformed frames, blocked TX, and recovery through fault reset.
#include <gtest/gtest.h>

#include "cia402_fixture.hpp"
#include "ogpoe/hal/can_error.hpp"

namespace co = ogpoe::hal::canopen;
namespace hal = ogpoe::hal;
using ogpoe::test::Cia402Rig;

namespace {
void move_a_bit(Cia402Rig& rig, int cycles) {
  for (int k = 0; k < cycles; ++k) {
    rig.master.set_target(0, -0.02 * std::min(1.0, k / 500.0));
    rig.step();
  }
}
}  // namespace

TEST(Cia402Robustness, DriveFaultMidMotionStopsEveryAxisWithCause) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  move_a_bit(rig, 300);
  ASSERT_TRUE(rig.master.running());
  rig.drives.drive(2).inject_fault(0x2310);  // overcurrent on node 3
  rig.run_until([&] { return rig.master.state() == co::MasterState::Faulted; }, 20);
  ASSERT_EQ(rig.master.state(), co::MasterState::Faulted);
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::DriveFault);
  EXPECT_EQ(rig.master.fault().joint, 2u);
  EXPECT_EQ(rig.master.fault().emcy_code, 0x2310);
  EXPECT_STREQ(co::emcy_text(0x2310), "output current (overcurrent)");
  // Safe stop: the others got quick stop and left Operation Enabled.
  for (int k = 0; k < 5; ++k) rig.step();
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_NE(rig.drives.drive(i).state(), co::Cia402State::OperationEnabled) << i;
  const std::int32_t frozen = rig.drives.drive(0).position_counts();
  for (int k = 0; k < 50; ++k) rig.step();
  EXPECT_EQ(rig.drives.drive(0).position_counts(), frozen) << "axis keeps still after safe stop";
  // Fault reset clears the latch and brings everything back.
  rig.master.fault_reset();
  ASSERT_TRUE(rig.run_until([&] { return rig.master.running(); }, 3000))
      << co::to_string(rig.master.fault().cause);
  EXPECT_GE(rig.master.joint(2).fault_resets, 1);
}

TEST(Cia402Robustness, PersistentFaultExhaustsResets) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  rig.drives.drive(4).inject_fault(0x4210, /*persistent=*/true);  // over-temperature
  rig.run_until([&] { return rig.master.state() == co::MasterState::Faulted; }, 20);
  rig.master.fault_reset();
  rig.run_until([&] { return rig.master.state() == co::MasterState::Faulted; }, 3000);
  EXPECT_EQ(rig.master.state(), co::MasterState::Faulted);
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::DriveFault);
  EXPECT_EQ(rig.master.fault().joint, 4u);
  EXPECT_EQ(rig.master.joint(4).fault_resets, rig.config.max_fault_resets);
}

TEST(Cia402Robustness, FollowingErrorFaultsTheDrive) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  rig.master.set_target(0, -0.100);  // a 100 mm step: far beyond the 10 mm following window
  rig.run_until([&] { return rig.master.state() == co::MasterState::Faulted; }, 20);
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::DriveFault);
  EXPECT_EQ(rig.master.fault().emcy_code, 0x8611);
  EXPECT_TRUE(rig.master.joint(0).statusword & co::sw::kFollowingError);
}

TEST(Cia402Robustness, BusOffIsReportedAsTheCause) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  rig.net.inject_bus_off(*rig.master_port);
  rig.step();
  EXPECT_EQ(rig.master.state(), co::MasterState::Faulted);
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::BusOff);
  EXPECT_EQ(rig.master.fault().bus.state, hal::CanBusState::BusOff);
  EXPECT_TRUE(rig.master.fault().bus.last_error & hal::can_error::kBusOff);
  EXPECT_EQ(rig.master_port->counters().bus_off, 1u);
  // After the controller restarts, a fault reset recovers.
  rig.net.restart(*rig.master_port);
  rig.master.fault_reset();
  EXPECT_TRUE(rig.run_until([&] { return rig.master.running(); }, 3000));
}

TEST(Cia402Robustness, ErrorPassiveIsASafeStopByDefault) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  const std::uint8_t d[8] = {0, hal::linux_can_err::kCrtlTxPassive, 0, 0, 0, 0, 135, 0};
  rig.net.inject_error_frame(
      *rig.master_port,
      hal::linux_can_err::kFlag | hal::linux_can_err::kCrtl | hal::linux_can_err::kCnt, d);
  rig.step();
  EXPECT_EQ(rig.master.state(), co::MasterState::Faulted);
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::BusErrorPassive);
  EXPECT_EQ(rig.master.fault().bus.state, hal::CanBusState::ErrorPassive);
  EXPECT_STREQ(co::to_string(co::FaultCause::BusErrorPassive), "bus error-passive");
}

TEST(Cia402Robustness, ErrorPassiveIsDecodedButNotFatalWhenConfigured) {
  Cia402Rig rig;
  rig.config.fault_on_error_passive = false;
  ASSERT_TRUE(rig.bring_up());
  const std::uint8_t d[8] = {0, hal::linux_can_err::kCrtlTxPassive, 0, 0, 0, 0, 135, 0};
  rig.net.inject_error_frame(
      *rig.master_port,
      hal::linux_can_err::kFlag | hal::linux_can_err::kCrtl | hal::linux_can_err::kCnt, d);
  for (int k = 0; k < 10; ++k) rig.step();
  EXPECT_TRUE(rig.master.running());
  EXPECT_EQ(rig.master_port->status().state, hal::CanBusState::ErrorPassive);
  EXPECT_EQ(rig.master_port->status().tx_error_count, 135);
  EXPECT_EQ(rig.master_port->counters().error_passive, 1u);
}

TEST(Cia402Robustness, SilentNodeTripsHeartbeatOrPdoTimeout) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  rig.drives.drive(1).set_silent(true);
  rig.run_until([&] { return rig.master.state() == co::MasterState::Faulted; }, 1000);
  ASSERT_EQ(rig.master.state(), co::MasterState::Faulted);
  // TPDOs stop first (200 ms) before heartbeats (500 ms).
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::PdoTimeout);
  EXPECT_EQ(rig.master.fault().joint, 1u);
}

TEST(Cia402Robustness, HeartbeatTimeoutWhenOnlyHeartbeatsStop) {
  Cia402Rig rig;
  rig.config.pdo_timeout_ms = 5000;
  ASSERT_TRUE(rig.bring_up());
  rig.drives.drive(5).set_silent(true);
  rig.run_until([&] { return rig.master.state() == co::MasterState::Faulted; }, 1000);
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::HeartbeatTimeout);
  EXPECT_EQ(rig.master.fault().joint, 5u);
}

TEST(Cia402Robustness, NodeResetWhileRunningIsDetected) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  rig.drives.drive(3).power_on();  // brown-out: boot-up message, pre-operational
  rig.run_until([&] { return rig.master.state() == co::MasterState::Faulted; }, 50);
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::NodeReset);
  EXPECT_EQ(rig.master.fault().joint, 3u);
}

TEST(Cia402Robustness, SdoAbortDuringConfigurationCarriesTheCode) {
  Cia402Rig rig;
  rig.drives.drive(0).refuse_sdo(co::kOdModesOfOperation, co::sdo::kAbortValueRange);
  ASSERT_FALSE(rig.bring_up(500));
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::SdoAbort);
  EXPECT_EQ(rig.master.fault().sdo_abort_code, co::sdo::kAbortValueRange);
  EXPECT_EQ(rig.master.fault().joint, 0u);
}

TEST(Cia402Robustness, MissingDriveTimesOutItsSdo) {
  Cia402Rig rig(false);
  ogpoe::sim::DriveParams p{};
  for (std::uint8_t n = 1; n <= 5; ++n) {  // node 6 is absent
    p.node_id = n;
    rig.drives.add(p);
  }
  ASSERT_FALSE(rig.bring_up(1000));
  EXPECT_EQ(rig.master.fault().cause, co::FaultCause::SdoTimeout);
  EXPECT_EQ(rig.master.fault().joint, 5u);
  EXPECT_EQ(rig.master.counters().sdo_retries, rig.config.sdo_retries);
}

TEST(Cia402Robustness, MalformedFramesAreCountedAndIgnored) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  hal::SimCanPort* rogue = rig.net.attach();
  hal::CanFrame f{};
  f.id = 0x181;  // TPDO1 of node 1, truncated to 3 bytes
  f.len = 3;
  rogue->send(f);
  f.id = 0x701;  // heartbeat with an undefined state
  f.len = 1;
  f.data[0] = 0x33;
  rogue->send(f);
  f.id = 0x081;  // EMCY truncated
  f.len = 2;
  rogue->send(f);
  f.id = 0x181;  // 29-bit id
  f.flags = hal::CanFrame::kFlagExtended;
  f.len = 6;
  rogue->send(f);
  for (int k = 0; k < 5; ++k) rig.step();
  EXPECT_EQ(rig.master.counters().invalid_frames, 4u);
  EXPECT_TRUE(rig.master.running());
  EXPECT_EQ(rig.master.joint(0).emcy_count, 0u);
}

TEST(Cia402Robustness, BlockedTxIsWouldBlockNotFatal) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.bring_up());
  rig.net.set_tx_blocked(*rig.master_port, true);
  for (int k = 0; k < 20; ++k) rig.step();  // 20 ms: shorter than the PDO timeout
  EXPECT_GT(rig.master.counters().tx_would_block, 0u);
  EXPECT_GT(rig.master_port->counters().tx_would_block, 0u);
  rig.net.set_tx_blocked(*rig.master_port, false);
  for (int k = 0; k < 20; ++k) rig.step();
  EXPECT_TRUE(rig.master.running());
}

TEST(Cia402Robustness, LostFramesDuringConfigurationAreRetried) {
  Cia402Rig rig;
  ASSERT_TRUE(rig.init());
  rig.master.start();
  rig.step();
  rig.net.drop_next(3);
  EXPECT_TRUE(rig.run_until([&] { return rig.master.running(); }, 3000));
  EXPECT_GT(rig.master.counters().sdo_retries, 0u);
}

TEST(Cia402Robustness, FaultResetSurvivesASlowStatusPath) {
  // The drives answer only every third SYNC period (a loaded bus or an emulated guest): the
  // master must not burn its fault-reset attempts on stale statuswords.
  Cia402Rig rig;
  rig.config.pdo_timeout_ms = 1000;
  ASSERT_TRUE(rig.init());
  auto slow_step = [&](int k) {
    rig.master.cycle();
    if (k % 3 == 0) rig.drives.poll(*rig.drive_port, rig.clock.now_ns());
    rig.clock.advance_ns(1000000);
  };
  rig.master.start();
  int k = 0;
  for (; k < 6000 && !rig.master.running(); ++k) slow_step(k);
  ASSERT_TRUE(rig.master.running()) << ogpoe::hal::canopen::to_string(rig.master.fault().cause);
  rig.drives.drive(2).inject_fault(0x2310);
  for (int i = 0; i < 100 && rig.master.state() != co::MasterState::Faulted; ++i) slow_step(k++);
  ASSERT_EQ(rig.master.fault().cause, co::FaultCause::DriveFault);
  rig.master.fault_reset();
  for (int i = 0; i < 6000 && !rig.master.running(); ++i) slow_step(k++);
  EXPECT_TRUE(rig.master.running()) << co::to_string(rig.master.fault().cause);
  EXPECT_EQ(rig.master.joint(2).fault_resets, 1);
}
