// The simulated NDI tracker of the concentric-tube robot, as its own process: it listens on the
// CAN interface to the drives' TPDO1 frames (position actual value), moves sim/ctr's TrueRobot
// to those joints, and serves the tip position over the NDI protocol on the master side of a
// pseudo-terminal, whose slave side is linked to --link (the path ogpoe-robot's tracker_device
// names). Killing this process closes the pty: the client sees a hang-up.
// --frames FILE logs "frame,measured_ns" (CLOCK_MONOTONIC) of every frame, for the robot's
// measured tracker latency (frame timestamps in its results CSV minus these).
//   ogpoe_hil_ctr_tracker vcan0 --link /tmp/ndi-tty [--seconds 300] [--seed S] [--frames FILE]
#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "hil_common.hpp"
#include "ogpoe/ctr/design.hpp"
#include "ogpoe/ctr/true_robot.hpp"
#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/hal/canopen/codec.hpp"
#include "ogpoe/hal/socketcan_bus.hpp"
#include "ogpoe/hal/termios_serial.hpp"
#include "ogpoe/sim/ndi_tracker.hpp"

using namespace ogpoe;
namespace co = ogpoe::hal::canopen;

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_term(int) {
  g_stop = 1;
}

/// The TrueRobot's tip at the joints the drives last reported on the bus.
class BusTip final : public sim::TipSource {
 public:
  BusTip() : robot_(ctr::rucker2010_design(), ctr::default_true_robot_params()) {}

  void on_frame(const hal::CanFrame& f) noexcept {
    const co::Message m = co::decode(f);
    if (m.kind != co::MessageKind::Tpdo1) return;
    for (std::size_t j = 0; j < co::kCtrJoints; ++j)
      if (co::kCtrJointTable[j].node_id == m.node_id) {
        q_(static_cast<Eigen::Index>(j)) = co::kCtrJointTable[j].to_unit(m.position_counts);
        seen_ |= 1U << j;
      }
  }
  void log_frames_to(std::FILE* f) noexcept { log_ = f; }
  bool tip_position_m(std::uint64_t t_ns, double p[3]) noexcept override {
    ++frame_;  // SimNdiTracker numbers its frames 1, 2, ... and asks once per frame
    if (log_ != nullptr)
      std::fprintf(log_, "%ld,%llu\n", frame_, static_cast<unsigned long long>(t_ns));
    if (seen_ != (1U << co::kCtrJoints) - 1) return false;  // not every drive heard yet
    ctr::TipState tip;
    if (robot_.move_to(q_, tip) != Status::Ok) {
      ++failed_;
      return false;
    }
    for (int k = 0; k < 3; ++k) p[k] = tip.position_m(k);
    ++frames_;
    return true;
  }
  long frames() const noexcept { return frames_; }
  long failed() const noexcept { return failed_; }

 private:
  ctr::TrueRobot robot_;
  ctr::JointVector q_ = ctr::JointVector::Zero();
  unsigned seen_ = 0;
  long frame_ = 0;
  long frames_ = 0;
  std::FILE* log_ = nullptr;
  long failed_ = 0;
};
}  // namespace

int main(int argc, char** argv) {
  const char* iface = argc > 1 ? argv[1] : "vcan0";
  const char* link = hil::arg_value(argc, argv, "--link", "/tmp/ndi-tty");
  const double seconds = std::atof(hil::arg_value(argc, argv, "--seconds", "300"));
  const unsigned long long seed =
      std::strtoull(hil::arg_value(argc, argv, "--seed", "0"), nullptr, 0);
  std::signal(SIGTERM, on_term);
  std::signal(SIGINT, on_term);

  hal::SocketCanBus bus;
  hal::SocketCanConfig cfg{};
  cfg.interface = iface;
  // Listen only: the TPDO1 range (0x181..0x1FF), no error frames.
  const hal::CanFilter tpdo{co::kCobTpdo1Base, 0x780, false};
  cfg.filters = &tpdo;
  cfg.filter_count = 1;
  cfg.error_frames = false;
  if (bus.init(cfg) != hal::IoStatus::Ok) {
    std::printf("hil_ctr_tracker: cannot open %s: %s\n", iface, std::strerror(bus.errno_value()));
    return 2;
  }
  int m = -1;
  int s = -1;
  char name[128] = {};
  if (hal::open_pty_pair(m, s, name, sizeof name) != hal::IoStatus::Ok) {
    std::printf("hil_ctr_tracker: openpty failed\n");
    return 2;
  }
  unlink(link);
  if (symlink(name, link) != 0) {
    std::printf("hil_ctr_tracker: cannot link %s -> %s: %s\n", link, name, std::strerror(errno));
    return 2;
  }
  hal::TermiosSerialPort port;
  if (port.init_fd(m, 115200) != hal::IoStatus::Ok) return 2;
  BusTip tip;
  const char* frames_path = hil::arg_value(argc, argv, "--frames", "");
  std::FILE* frames_log = frames_path[0] != '\0' ? std::fopen(frames_path, "w") : nullptr;
  if (frames_log != nullptr) tip.log_frames_to(frames_log);
  sim::TrackerParams params{};
  if (seed != 0) params.seed = seed;
  sim::SimNdiTracker tracker;
  tracker.init(port, tip, params);
  std::printf("hil_ctr_tracker: serving %s (%s), tip from %s TPDO1\n", link, name, iface);
  std::fflush(stdout);
  hal::LinuxClock clock;
  const std::uint64_t end = clock.now_ns() + static_cast<std::uint64_t>(seconds * 1e9);
  while (!g_stop && clock.now_ns() < end) {
    hal::CanFrame f{};
    while (bus.receive(f) == hal::IoStatus::Ok) tip.on_frame(f);
    tracker.poll(clock.now_ns());
    clock.sleep_until_ns(clock.now_ns() + 500000);
  }
  std::printf("hil_ctr_tracker: %ld frames measured, %ld failed solves\n", tip.frames(),
              tip.failed());
  if (frames_log != nullptr) std::fclose(frames_log);
  close(s);
  unlink(link);
  return 0;
}
