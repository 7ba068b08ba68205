// Shared set-up: a Cia402Master and six simulated CTR drives on one SimCanNetwork, stepped in
// lock-step on a ManualClock at the SYNC period (deterministic, no threads).
#pragma once

#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/hal/null.hpp"
#include "ogpoe/hal/sim_can.hpp"
#include "ogpoe/sim/cia402_drive.hpp"

namespace ogpoe::test {

struct Cia402Rig {
  hal::ManualClock clock{1000000000ULL};
  hal::SimCanNetwork net{clock};
  hal::SimCanPort* master_port = net.attach();
  hal::SimCanPort* drive_port = net.attach();
  hal::canopen::Cia402Master master;
  sim::SimDriveChain drives;
  hal::canopen::MasterConfig config{};

  explicit Cia402Rig(bool add_drives = true) {
    if (add_drives) drives.add_ctr_drives();
  }
  /// Binds the master; the drives power up first (boot-up messages), as on a real machine.
  bool init() {
    drives.poll(*drive_port, clock.now_ns());
    return master.init(*master_port, clock, config);
  }
  /// One SYNC period: master cycle, drives react, time advances.
  void step() {
    master.cycle();
    drives.poll(*drive_port, clock.now_ns());
    clock.advance_ns(static_cast<std::uint64_t>(config.sync_period_us) * 1000ULL);
  }
  /// Steps until pred() or n steps; returns whether pred() became true.
  template <typename Pred>
  bool run_until(Pred pred, int n) {
    for (int i = 0; i < n; ++i) {
      if (pred()) return true;
      step();
    }
    return pred();
  }
  bool bring_up(int n = 3000) {
    if (!init()) return false;
    master.start();
    return run_until([&] { return master.running(); }, n);
  }
};

}  // namespace ogpoe::test
