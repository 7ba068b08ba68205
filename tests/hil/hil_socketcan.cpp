// SocketCanBus against a real kernel's vcan0: acceptance filters (standard and extended),
// kernel receive timestamps mapped onto CLOCK_MONOTONIC, and error-frame decoding. The error
// frames are injected from a second raw socket, as can-utils' canerrsim does on vcan.
//   ogpoe_hil_socketcan vcan0
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "hil_common.hpp"
#include "ogpoe/hal/socketcan_bus.hpp"

using namespace ogpoe;

namespace {
int raw_socket(const char* iface) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return -1;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface, IFNAMSIZ - 1);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return -1;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) return -1;
  return fd;
}
bool inject(int fd, canid_t id, const std::uint8_t (&d)[8]) {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = CAN_ERR_DLC;
  std::memcpy(f.data, d, 8);
  return write(fd, &f, sizeof(f)) == static_cast<ssize_t>(sizeof(f));
}
/// Polls `bus` for up to 1 s; returns the number of data frames received into out[].
int drain(hal::SocketCanBus& bus, hal::CanFrame* out, int max) {
  hal::LinuxClock clock;
  const std::uint64_t end = clock.now_ns() + 1000000000ULL;
  int n = 0;
  while (clock.now_ns() < end) {
    hal::CanFrame f{};
    const hal::IoStatus st = bus.receive(f);
    if (st == hal::IoStatus::Ok && n < max) out[n++] = f;
    if (st == hal::IoStatus::WouldBlock) usleep(2000);
    if (st == hal::IoStatus::WouldBlock && n > 0) break;
  }
  return n;
}
}  // namespace

int main(int argc, char** argv) {
  hil::Checker c("hil_socketcan");
  const char* iface = argc > 1 ? argv[1] : "vcan0";
  hal::LinuxClock clock;
  // A: TPDO1 range (0x180 | node) and one extended id; B: everything.
  const hal::CanFilter filters[2] = {{0x180, 0x780, false}, {0x1ABCDE, 0x1FFFFFFF, true}};
  hal::SocketCanConfig fa{};
  fa.interface = iface;
  fa.filters = filters;
  fa.filter_count = 2;
  hal::SocketCanConfig fb{};
  fb.interface = iface;
  hal::SocketCanBus a;
  hal::SocketCanBus b;
  if (!c.check(a.init(fa) == hal::IoStatus::Ok && b.init(fb) == hal::IoStatus::Ok,
               "two SocketCAN sockets with filters, error frames, SO_TIMESTAMPNS")) {
    std::printf("hil_socketcan: %s\n", std::strerror(a.errno_value()));
    return 1;
  }
  const std::uint64_t t_before = clock.now_ns();
  const std::uint32_t ids[5] = {0x181, 0x201, 0x701, 0x1FF, 0x1ABCDE};
  for (int i = 0; i < 5; ++i) {
    hal::CanFrame f{};
    f.id = ids[i];
    f.flags = i == 4 ? hal::CanFrame::kFlagExtended : 0;
    f.len = 2;
    f.data[0] = static_cast<std::uint8_t>(i);
    c.check(b.send(f) == hal::IoStatus::Ok, "send");
  }
  hal::CanFrame got[8];
  const int n = drain(a, got, 8);
  const std::uint64_t t_after = clock.now_ns();
  std::printf("hil_socketcan: filtered socket received %d frames\n", n);
  c.check(n == 3 && got[0].id == 0x181 && got[1].id == 0x1FF && got[2].id == 0x1ABCDE &&
              got[2].extended() && !got[0].extended(),
          "filters pass 0x181, 0x1FF and extended 0x1ABCDE, drop 0x201 and 0x701");
  bool ts_ok = n > 0;
  for (int i = 0; i < n; ++i)
    ts_ok = ts_ok && got[i].timestamp_ns + 5000000ULL >= t_before &&
            got[i].timestamp_ns <= t_after + 5000000ULL;
  c.check(ts_ok, "kernel timestamps lie between send and receive on CLOCK_MONOTONIC (+-5 ms)");

  const int inj = raw_socket(iface);
  if (!c.check(inj >= 0, "raw injector socket")) return 1;
  const std::uint8_t passive[8] = {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 136, 5};
  inject(inj, CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT, passive);
  drain(a, got, 8);
  const hal::CanBusStatus s1 = a.status();
  std::printf("hil_socketcan: after CRTL_TX_PASSIVE: %s TEC=%u REC=%u\n", hal::to_string(s1.state),
              s1.tx_error_count, s1.rx_error_count);
  c.check(s1.state == hal::CanBusState::ErrorPassive && s1.tx_error_count == 136 &&
              s1.rx_error_count == 5 && (s1.last_error & hal::can_error::kController),
          "error-passive decoded with TEC/REC");
  const std::uint8_t zero[8] = {};
  inject(inj, CAN_ERR_FLAG | CAN_ERR_BUSOFF, zero);
  drain(a, got, 8);
  hal::CanFrame f{};
  f.id = 0x123;
  c.check(a.status().state == hal::CanBusState::BusOff && a.counters().bus_off == 1 &&
              a.send(f) == hal::IoStatus::Error,
          "bus-off decoded; send refused in bus-off");
  inject(inj, CAN_ERR_FLAG | CAN_ERR_RESTARTED, zero);
  drain(a, got, 8);
  c.check(a.status().state == hal::CanBusState::ErrorActive && a.send(f) == hal::IoStatus::Ok,
          "controller restart decoded: error-active, sending again");
  // B (no acceptance filter) drains its queue: A's 0x123 plus the same 3 error frames (B's own
  // sends are not looped back to it).
  hal::CanFrame all[8];
  const int nb = drain(b, all, 8);
  c.check(nb == 1 && all[0].id == 0x123 && b.counters().error_frames == 3 &&
              b.counters().bus_off == 1 && b.status().state == hal::CanBusState::ErrorActive,
          "second socket: A's frame and the same 3 error frames decoded");
  close(inj);
  std::printf("hil_socketcan: A error_frames=%llu rx=%llu; B error_frames=%llu\n",
              static_cast<unsigned long long>(a.counters().error_frames),
              static_cast<unsigned long long>(a.counters().rx_frames),
              static_cast<unsigned long long>(b.counters().error_frames));
  return c.exit_code();
}
