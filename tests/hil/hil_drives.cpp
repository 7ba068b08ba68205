// Six simulated CiA 402 drives (nodes 1..6) on a SocketCAN interface, until SIGTERM or
// --seconds. Optional fault injection: --fault-node N --fault-at-sync K injects EMCY 0x2310
// (overcurrent) on node N after it has seen K SYNCs (deterministic: counted in SYNCs).
// --ctr-home starts the drives at the CTR's home configuration (sim/ctr rucker2010_home, the
// start of ogpoe-robot's and the in-process experiment's runs) instead of zero counts.
//   ogpoe_hil_drives vcan0 [--seconds 60] [--fault-node 3 --fault-at-sync 2500] [--ctr-home]
#include <csignal>
#include <cstdio>
#include <cstdlib>

#include "hil_common.hpp"
#include "ogpoe/ctr/design.hpp"
#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/hal/socketcan_bus.hpp"
#include "ogpoe/sim/cia402_drive.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_term(int) {
  g_stop = 1;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace ogpoe;
  const char* iface = argc > 1 ? argv[1] : "vcan0";
  const double seconds = std::atof(hil::arg_value(argc, argv, "--seconds", "60"));
  const int fault_node = std::atoi(hil::arg_value(argc, argv, "--fault-node", "0"));
  const long fault_at = std::atol(hil::arg_value(argc, argv, "--fault-at-sync", "0"));
  std::signal(SIGTERM, on_term);
  std::signal(SIGINT, on_term);

  hal::SocketCanBus bus;
  hal::SocketCanConfig cfg{};
  cfg.interface = iface;
  if (bus.init(cfg) != hal::IoStatus::Ok) {
    std::printf("hil_drives: cannot open %s: %s\n", iface, std::strerror(bus.errno_value()));
    return 2;
  }
  sim::SimDriveChain chain;
  std::int32_t home_counts[hal::canopen::kCtrJoints];
  const ctr::JointVector home = ctr::rucker2010_home();
  for (std::size_t j = 0; j < hal::canopen::kCtrJoints; ++j)
    home_counts[j] = hal::canopen::kCtrJointTable[j].to_counts(home(static_cast<Eigen::Index>(j)));
  chain.add_ctr_drives(hil::has_flag(argc, argv, "--ctr-home") ? home_counts : nullptr);
  hal::LinuxClock clock;
  const std::uint64_t t_end = clock.now_ns() + static_cast<std::uint64_t>(seconds * 1e9);
  bool injected = false;
  std::uint64_t next = clock.now_ns();
  while (!g_stop && clock.now_ns() < t_end) {
    chain.poll(bus, clock.now_ns());
    if (fault_node > 0 && !injected) {
      sim::SimCia402Drive* d = chain.by_node(static_cast<std::uint8_t>(fault_node));
      if (d != nullptr && d->syncs() >= static_cast<std::uint32_t>(fault_at)) {
        d->inject_fault(0x2310);
        injected = true;
        std::printf("hil_drives: injected EMCY 0x2310 on node %d at SYNC %u\n", fault_node,
                    d->syncs());
      }
    }
    next += 1000000;  // 1 kHz polling: replies within a quarter of the 4 ms SYNC period
    clock.sleep_until_ns(next);
    if (clock.now_ns() > next + 10000000ULL) next = clock.now_ns();  // emulation stalls
  }
  for (std::size_t i = 0; i < chain.size(); ++i) {
    sim::SimCia402Drive& d = chain.drive(i);
    std::printf("hil_drives: node %u nmt=%s state=%s syncs=%u pos=%d counts\n", d.node_id(),
                hal::canopen::to_string(d.nmt()), hal::canopen::to_string(d.state()), d.syncs(),
                d.position_counts());
  }
  const hal::CanCounters& c = bus.counters();
  std::printf("hil_drives: tx=%llu rx=%llu tx_would_block=%llu errors=%llu\n",
              static_cast<unsigned long long>(c.tx_frames),
              static_cast<unsigned long long>(c.rx_frames),
              static_cast<unsigned long long>(c.tx_would_block),
              static_cast<unsigned long long>(c.tx_errors + c.rx_errors));
  return 0;
}
