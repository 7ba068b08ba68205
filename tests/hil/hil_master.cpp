// The CiA 402 master over SocketCAN against six drives (ogpoe_hil_drives, another process):
// bring-up to Operation Enabled, 2 s of cyclic sinusoidal targets followed, settle, optional
// expected drive fault + fault reset, orderly stop. Asserts function, never latency.
//   ogpoe_hil_master vcan0 [--expect-fault 3:2310] [--no-rt]
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "hil_common.hpp"
#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/hal/socketcan_bus.hpp"

namespace co = ogpoe::hal::canopen;
using namespace ogpoe;

namespace {
// 4 ms SYNC period in the emulated guest: at 1 kHz the SCHED_FIFO master saturates the single
// TCG vCPU and starves the SCHED_OTHER softirq thread that delivers vcan frames (PREEMPT_RT
// runs NET_RX in ksoftirqd), so frames would be dropped at the backlog. Real hardware: 1 ms.
constexpr std::uint64_t kPeriodNs = 4000000;

struct Loop {
  hal::LinuxClock clock;
  co::Cia402Master master;
  std::uint64_t next_ns = 0;
  void cycle() {
    master.cycle();
    next_ns += kPeriodNs;
    clock.sleep_until_ns(next_ns);
    if (clock.now_ns() > next_ns + 20000000ULL) next_ns = clock.now_ns();  // emulation stall
  }
  template <typename Pred>
  bool run_until(Pred p, double timeout_s) {
    const std::uint64_t end = clock.now_ns() + static_cast<std::uint64_t>(timeout_s * 1e9);
    while (!p()) {
      if (clock.now_ns() > end) return false;
      cycle();
    }
    return true;
  }
};

double target_of(std::size_t j, double t_s) {
  const double amp = j < 3 ? 0.005 : 0.25;   // 5 mm / 0.25 rad at 0.5 Hz
  const double base = j < 3 ? -0.030 : 0.0;  // beta_i <= 0 (tube carriages behind the plate)
  const double ramp = std::fmin(1.0, t_s / 0.5);
  return ramp * (base + amp * std::sin(2 * M_PI * 0.5 * t_s));
}
}  // namespace

int main(int argc, char** argv) {
  hil::Checker c("hil_master");
  const char* iface = argc > 1 ? argv[1] : "vcan0";
  const char* expect = hil::arg_value(argc, argv, "--expect-fault", nullptr);
  if (!hil::has_flag(argc, argv, "--no-rt")) hil::go_realtime(c, 80);

  hal::SocketCanBus bus;
  hal::SocketCanConfig cfg{};
  cfg.interface = iface;
  if (!c.check(bus.init(cfg) == hal::IoStatus::Ok, "SocketCAN raw socket bound")) {
    std::printf("hil_master: %s: %s\n", iface, std::strerror(bus.errno_value()));
    return 1;
  }
  static Loop loop;  // static: the master's tables stay off the (locked) stack
  co::MasterConfig mc{};
  // Generous supervision: emulated time stalls for tens of ms under TCG.
  mc.sync_period_us = static_cast<std::uint32_t>(kPeriodNs / 1000);
  mc.heartbeat_timeout_ms = 3000;
  mc.pdo_timeout_ms = 2000;
  mc.sdo_timeout_ms = 500;
  mc.state_timeout_ms = 5000;
  mc.following_error_window_counts = 409600;  // 100 mm: stalls must not trip it
  if (!c.check(loop.master.init(bus, loop.clock, mc), "master configured (6 joints)")) return 1;
  loop.next_ns = loop.clock.now_ns();
  loop.master.start();
  const bool up = loop.run_until([&] { return loop.master.running(); }, 20.0);
  c.check(up, "all six drives reached Operation Enabled (csp)");
  if (!up) {
    std::printf("hil_master: state=%s cause=%s joint=%zu\n", co::to_string(loop.master.state()),
                co::to_string(loop.master.fault().cause), loop.master.fault().joint);
    return 1;
  }
  for (std::size_t j = 0; j < 6; ++j) {
    const co::JointStatus& js = loop.master.joint(j);
    std::printf("hil_master: %s node %u: %s, statusword 0x%04X\n", loop.master.scale(j).name,
                loop.master.scale(j).node_id, co::to_string(js.state), js.statusword);
  }

  // Cyclic targets for 2 s; every joint must move with the target.
  double travel[6] = {};
  double last[6] = {};
  for (std::size_t j = 0; j < 6; ++j) last[j] = loop.master.joint(j).actual_unit;
  const std::uint64_t t0 = loop.clock.now_ns();
  bool running = true;
  while (running && loop.clock.now_ns() - t0 < 2000000000ULL) {
    const double t = static_cast<double>(loop.clock.now_ns() - t0) * 1e-9;
    for (std::size_t j = 0; j < 6; ++j) loop.master.set_target(j, target_of(j, t));
    loop.cycle();
    running = loop.master.running();
    for (std::size_t j = 0; j < 6; ++j) {
      travel[j] += std::fabs(loop.master.joint(j).actual_unit - last[j]);
      last[j] = loop.master.joint(j).actual_unit;
    }
  }
  c.check(running, "running throughout the cyclic phase");
  bool moved = true;
  for (std::size_t j = 0; j < 6; ++j) moved = moved && travel[j] > (j < 3 ? 0.005 : 0.25);
  c.check(moved, "every joint travelled with its cyclic target");
  // Hold the last target: the first-order lag must converge to it.
  const double t_end = static_cast<double>(loop.clock.now_ns() - t0) * 1e-9;
  for (std::size_t j = 0; j < 6; ++j) loop.master.set_target(j, target_of(j, t_end));
  loop.run_until([] { return false; }, 0.5);
  bool settled = true;
  for (std::size_t j = 0; j < 6; ++j) {
    const co::JointStatus& js = loop.master.joint(j);
    const double err = std::fabs(js.actual_unit - loop.master.scale(j).to_unit(js.target_counts));
    std::printf("hil_master: %s target %.6f actual %.6f (|err| %.2e)\n", loop.master.scale(j).name,
                loop.master.scale(j).to_unit(js.target_counts), js.actual_unit, err);
    settled = settled && std::abs(js.actual_counts - js.target_counts) <= 2;
  }
  c.check(settled, "actual positions settled on the targets (<= 2 counts)");

  if (expect != nullptr) {
    const int node = std::atoi(expect);
    const char* colon = std::strchr(expect, ':');
    const unsigned code =
        colon != nullptr ? static_cast<unsigned>(std::strtoul(colon + 1, nullptr, 16)) : 0;
    const bool faulted =
        loop.run_until([&] { return loop.master.state() == co::MasterState::Faulted; }, 10.0);
    const co::MasterFault& f = loop.master.fault();
    std::printf("hil_master: fault cause=%s joint=%zu emcy=0x%04X (%s)\n", co::to_string(f.cause),
                f.joint, f.emcy_code, co::emcy_text(f.emcy_code));
    c.check(faulted && f.cause == co::FaultCause::DriveFault &&
                loop.master.scale(f.joint).node_id == node && f.emcy_code == code,
            "injected drive fault detected with its EMCY cause");
    const auto none_enabled = [&] {
      for (std::size_t j = 0; j < 6; ++j)
        if (loop.master.joint(j).state == co::Cia402State::OperationEnabled) return false;
      return true;
    };
    const bool stopped = loop.run_until(none_enabled, 2.0);  // function, not latency
    c.check(stopped, "safe stop: no drive left in Operation Enabled");
    loop.master.fault_reset();
    const bool back = loop.run_until([&] { return loop.master.running(); }, 20.0);
    if (!back)
      std::printf("hil_master: after reset: state=%s cause=%s joint=%zu\n",
                  co::to_string(loop.master.state()), co::to_string(loop.master.fault().cause),
                  loop.master.fault().joint);
    c.check(back, "fault reset brought every drive back to Operation Enabled");
  }
  loop.master.stop();
  loop.clock.sleep_until_ns(loop.clock.now_ns() + 50000000ULL);  // let the drives see it
  const hal::CanCounters& bc = bus.counters();
  const co::MasterCounters& mcn = loop.master.counters();
  std::printf(
      "hil_master: cycles=%llu syncs=%llu tpdos=%llu sdo=%llu invalid=%llu "
      "tx_would_block=%llu bus_errors=%llu bus=%s\n",
      static_cast<unsigned long long>(mcn.cycles), static_cast<unsigned long long>(mcn.syncs_sent),
      static_cast<unsigned long long>(mcn.tpdos_received),
      static_cast<unsigned long long>(mcn.sdo_transfers),
      static_cast<unsigned long long>(mcn.invalid_frames),
      static_cast<unsigned long long>(bc.tx_would_block),
      static_cast<unsigned long long>(bc.tx_errors + bc.rx_errors),
      hal::to_string(bus.status().state));
  c.check(mcn.invalid_frames == 0, "no malformed frames on the bus");
  return c.exit_code();
}
