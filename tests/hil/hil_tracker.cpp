// The NDI tracker client against the simulated tracker over a kernel pseudo-terminal pair
// (openpty): the tracker runs in a forked child on the master side, the client on the slave
// side through TermiosSerialPort. Checks bring-up, a 40 Hz stream that follows a moving tip,
// and recovery from garbage + corrupted replies injected on SIGUSR1.
//   ogpoe_hil_tracker
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>

#include "hil_common.hpp"
#include "ogpoe/hal/ndi/tracker_client.hpp"
#include "ogpoe/hal/termios_serial.hpp"
#include "ogpoe/sim/ndi_tracker.hpp"

using namespace ogpoe;

namespace {
volatile std::sig_atomic_t g_inject = 0;
void on_usr1(int) {
  g_inject = 1;
}

/// A tip moving on a 20 mm circle at 0.5 Hz (the robot is not needed for the protocol test).
class CircleTip final : public sim::TipSource {
 public:
  bool tip_position_m(std::uint64_t t_ns, double p[3]) noexcept override {
    const double t = static_cast<double>(t_ns) * 1e-9;
    p[0] = 0.02 * std::cos(M_PI * t);
    p[1] = 0.02 * std::sin(M_PI * t);
    p[2] = 0.1;
    return true;
  }
};

int run_tracker(int fd) {
  std::signal(SIGUSR1, on_usr1);
  hal::TermiosSerialPort port;
  if (port.init_fd(fd, 115200) != hal::IoStatus::Ok) return 2;
  CircleTip tip;
  sim::SimNdiTracker tracker;
  tracker.init(port, tip, sim::TrackerParams{});
  hal::LinuxClock clock;
  const std::uint64_t end = clock.now_ns() + 60000000000ULL;
  while (clock.now_ns() < end && getppid() != 1) {
    if (g_inject) {
      g_inject = 0;
      tracker.inject_garbage(64);
      tracker.corrupt_next_reply(12, 0x10);
    }
    tracker.poll(clock.now_ns());
    clock.sleep_until_ns(clock.now_ns() + 500000);
  }
  return 0;
}
}  // namespace

int main() {
  hil::Checker c("hil_tracker");
  int m = -1;
  int s = -1;
  char name[128] = {};
  if (!c.check(hal::open_pty_pair(m, s, name, sizeof(name)) == hal::IoStatus::Ok, "openpty"))
    return 1;
  std::printf("hil_tracker: pty slave %s\n", name);
  const pid_t child = fork();
  if (child == 0) {
    close(s);
    _exit(run_tracker(m));
  }
  close(m);
  hal::TermiosSerialPort port;
  c.check(port.init_fd(s, 115200) == hal::IoStatus::Ok, "termios raw 115200 8N1, non-blocking");
  hal::LinuxClock clock;
  hal::ndi::TrackerConfig cfg{};
  cfg.reply_timeout_ms = 500;  // emulated time can stall
  cfg.max_tracking_timeouts = 20;
  hal::ndi::NdiTrackerClient client;
  client.init(port, clock, cfg);
  client.start();
  const std::uint64_t t_up = clock.now_ns() + 15000000000ULL;
  while (!client.tracking() && client.state() != hal::ndi::TrackerState::Error &&
         clock.now_ns() < t_up) {
    client.poll();
    clock.sleep_until_ns(clock.now_ns() + 1000000);
  }
  c.check(client.tracking(), "INIT / PHSR / PINIT / PENA / TSTART: tracking");
  c.check(client.tool_count() == 1 && client.handle(0) == 0x0A, "one tool on handle 0A");

  auto collect = [&](int wanted, double timeout_s, double& max_dev_m, std::uint32_t& bad_order) {
    int got = 0;
    std::uint32_t last = 0;
    const std::uint64_t end = clock.now_ns() + static_cast<std::uint64_t>(timeout_s * 1e9);
    while (got < wanted && clock.now_ns() < end && client.tracking()) {
      client.poll();
      hal::ndi::TrackerSample smp;
      if (client.take_sample(smp) && smp.valid) {
        ++got;
        if (smp.frame_number <= last) ++bad_order;
        last = smp.frame_number;
        // On the 20 mm circle at z = 0.1 - 0.3 m (tracker frame), within noise.
        const double r = std::hypot(smp.position_m[0], smp.position_m[1]);
        max_dev_m = std::fmax(max_dev_m, std::fabs(r - 0.02));
        max_dev_m = std::fmax(max_dev_m, std::fabs(smp.position_m[2] + 0.2));
      }
      clock.sleep_until_ns(clock.now_ns() + 1000000);
    }
    return got;
  };
  double dev = 0.0;
  std::uint32_t bad_order = 0;
  const int n1 = collect(80, 20.0, dev, bad_order);
  std::printf("hil_tracker: %d samples, max deviation from the circle %.2f mm\n", n1, dev * 1e3);
  c.check(n1 == 80, "80 valid samples (2 s at 40 Hz)");
  c.check(bad_order == 0, "frame numbers strictly increase");
  c.check(dev < 0.003, "samples follow the moving tip (< 3 mm incl. 0.48 mm RMS noise)");

  kill(child, SIGUSR1);  // garbage + a corrupted reply on the line
  dev = 0.0;
  const int n2 = collect(40, 20.0, dev, bad_order);
  const hal::ndi::ParserCounters& pc = client.parser_counters();
  std::printf(
      "hil_tracker: after injection: %d samples, crc_errors=%llu garbage_bytes=%llu "
      "timeouts=%llu\n",
      n2, static_cast<unsigned long long>(pc.crc_errors),
      static_cast<unsigned long long>(pc.garbage_bytes),
      static_cast<unsigned long long>(client.counters().timeouts));
  c.check(pc.garbage_bytes > 0 && pc.crc_errors > 0, "garbage and the CRC error were detected");
  c.check(n2 == 40 && client.tracking(), "stream resynchronised and kept tracking");
  client.stop();
  const std::uint64_t t_stop = clock.now_ns() + 5000000000ULL;
  while (client.state() == hal::ndi::TrackerState::Stopping && clock.now_ns() < t_stop) {
    client.poll();
    clock.sleep_until_ns(clock.now_ns() + 1000000);
  }
  c.check(client.state() == hal::ndi::TrackerState::Idle, "TSTOP acknowledged");
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  return c.exit_code();
}
