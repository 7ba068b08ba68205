// The HAL implementations themselves: null, simulated CAN network and serial link, Linux
// termios over a real pseudo-terminal pair, the Linux clock, SocketCAN where the kernel has
// CAN (skipped here otherwise), and the error-frame decoder.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "ogpoe/hal/can_error.hpp"
#include "ogpoe/hal/linux_clock.hpp"
#include "ogpoe/hal/ndi/tracker_client.hpp"
#include "ogpoe/hal/null.hpp"
#include "ogpoe/hal/sim_can.hpp"
#include "ogpoe/hal/sim_serial.hpp"
#include "ogpoe/hal/socketcan_bus.hpp"
#include "ogpoe/hal/termios_serial.hpp"
#include "ogpoe/sim/ndi_tracker.hpp"

namespace hal = ogpoe::hal;

TEST(NullHal, CompletesTheInterfaces) {
  hal::NullCanBus can;
  hal::CanBus& bus = can;
  hal::CanFrame f{};
  EXPECT_EQ(bus.send(f), hal::IoStatus::Ok);
  EXPECT_EQ(bus.receive(f), hal::IoStatus::WouldBlock);
  EXPECT_EQ(bus.counters().tx_frames, 1u);
  hal::NullSerialPort serial(9600);
  const std::uint8_t b[3] = {1, 2, 3};
  std::size_t w = 0;
  EXPECT_EQ(serial.write(b, 3, w), hal::IoStatus::Ok);
  EXPECT_EQ(w, 3u);
  hal::SerialChunk c;
  std::uint8_t r[4];
  EXPECT_EQ(serial.read(r, 4, c), hal::IoStatus::WouldBlock);
  EXPECT_EQ(serial.baud(), 9600u);
  hal::ManualClock clock(10);
  EXPECT_EQ(clock.sleep_until_ns(50), hal::IoStatus::Ok);
  EXPECT_EQ(clock.now_ns(), 50u);
  EXPECT_STREQ(hal::to_string(hal::IoStatus::WouldBlock), "would block");
}

TEST(SimCan, BroadcastsWithTimestampsAndBoundsRings) {
  hal::ManualClock clock(777);
  hal::SimCanNetwork net(clock);
  hal::SimCanPort* a = net.attach();
  hal::SimCanPort* b = net.attach();
  hal::SimCanPort* c = net.attach();
  hal::CanFrame f{};
  f.id = 0x123;
  f.len = 2;
  f.data[0] = 0xAB;
  ASSERT_EQ(a->send(f), hal::IoStatus::Ok);
  hal::CanFrame got{};
  EXPECT_EQ(a->receive(got), hal::IoStatus::WouldBlock) << "no self-reception";
  ASSERT_EQ(b->receive(got), hal::IoStatus::Ok);
  EXPECT_EQ(got.id, 0x123u);
  EXPECT_EQ(got.data[0], 0xAB);
  EXPECT_EQ(got.timestamp_ns, 777u);
  ASSERT_EQ(c->receive(got), hal::IoStatus::Ok);
  for (std::size_t i = 0; i < hal::SimCanPort::kRxCapacity + 5; ++i) a->send(f);
  EXPECT_EQ(b->pending(), hal::SimCanPort::kRxCapacity);
  EXPECT_EQ(b->counters().rx_overflow, 5u);
  f.len = 9;
  EXPECT_EQ(a->send(f), hal::IoStatus::Error);
  for (std::size_t i = 0; i < hal::SimCanNetwork::kMaxPorts - 3; ++i)
    EXPECT_NE(net.attach(), nullptr);
  EXPECT_EQ(net.attach(), nullptr);
}

TEST(CanErrorDecoder, DecodesBusOffPassiveWarningAndRestart) {
  namespace e = hal::linux_can_err;
  hal::CanBusStatus st{};
  hal::CanCounters c{};
  std::uint8_t d[8] = {};
  EXPECT_FALSE(hal::decode_can_error_frame(0x123, d, 8, 1, st, c)) << "not an error frame";
  d[1] = e::kCrtlRxWarning;
  ASSERT_TRUE(hal::decode_can_error_frame(e::kFlag | e::kCrtl, d, 8, 10, st, c));
  EXPECT_EQ(st.state, hal::CanBusState::ErrorWarning);
  d[1] = e::kCrtlTxPassive;
  d[6] = 140;
  d[7] = 3;
  hal::decode_can_error_frame(e::kFlag | e::kCrtl | e::kCnt, d, 8, 20, st, c);
  EXPECT_EQ(st.state, hal::CanBusState::ErrorPassive);
  EXPECT_EQ(st.tx_error_count, 140);
  EXPECT_EQ(st.rx_error_count, 3);
  hal::decode_can_error_frame(e::kFlag | e::kBusOff | e::kAck, d, 8, 30, st, c);
  EXPECT_EQ(st.state, hal::CanBusState::BusOff);
  EXPECT_TRUE(st.last_error & hal::can_error::kBusOff);
  EXPECT_TRUE(st.last_error & hal::can_error::kNoAck);
  EXPECT_EQ(st.last_error_ns, 30u);
  d[1] = e::kCrtlActive;  // "active" cannot leave bus-off; only a restart can
  hal::decode_can_error_frame(e::kFlag | e::kCrtl, d, 8, 35, st, c);
  EXPECT_EQ(st.state, hal::CanBusState::BusOff);
  hal::decode_can_error_frame(e::kFlag | e::kRestarted, d, 3, 40, st, c);
  EXPECT_EQ(st.state, hal::CanBusState::ErrorActive);
  EXPECT_EQ(c.bus_off, 1u);
  EXPECT_EQ(c.error_passive, 1u);
  EXPECT_EQ(c.error_warning, 1u);
  EXPECT_EQ(c.restarts, 1u);
  EXPECT_EQ(c.error_frames, 5u);
  EXPECT_EQ(c.no_ack, 1u);
}

TEST(SimSerial, PairMovesBytesBothWaysAndCorruptsOnDemand) {
  hal::ManualClock clock(42);
  hal::SimSerialLink link(clock, 115200);
  const std::uint8_t msg[4] = {'A', 'B', 'C', 'D'};
  std::size_t w = 0;
  link.corrupt_next_byte(link.a(), 0x01);
  ASSERT_EQ(link.a().write(msg, 4, w), hal::IoStatus::Ok);
  std::uint8_t buf[8];
  hal::SerialChunk c;
  ASSERT_EQ(link.b().read(buf, sizeof(buf), c), hal::IoStatus::Ok);
  EXPECT_EQ(c.bytes, 4u);
  EXPECT_EQ(c.timestamp_ns, 42u);
  EXPECT_EQ(buf[0], 'A' ^ 0x01);
  EXPECT_EQ(buf[1], 'B');
  EXPECT_EQ(link.a().read(buf, sizeof(buf), c), hal::IoStatus::WouldBlock);
  // 4 bytes at 115200 8N1 take 347 us: the arrival bound is earlier by that much.
  c.bytes = 4;
  c.timestamp_ns = 1000000;
  EXPECT_EQ(hal::earliest_arrival_ns(c, 115200), 1000000u - 347222u);
}

TEST(LinuxClock, IsMonotonicAndSleepsUntilDeadline) {
  hal::LinuxClock clock;
  const std::uint64_t t0 = clock.now_ns();
  ASSERT_EQ(clock.sleep_until_ns(t0 + 2000000), hal::IoStatus::Ok);
  EXPECT_GE(clock.now_ns(), t0 + 2000000);
}

TEST(TermiosSerial, TrackerClientOverARealPty) {
  int m = -1;
  int s = -1;
  char name[128];
  ASSERT_EQ(hal::open_pty_pair(m, s, name, sizeof(name)), hal::IoStatus::Ok)
      << std::strerror(errno);
  EXPECT_EQ(std::strncmp(name, "/dev/pts/", 9), 0) << name;
  hal::TermiosSerialPort host;
  hal::TermiosSerialPort device;
  ASSERT_EQ(host.init_fd(s, 115200), hal::IoStatus::Ok) << std::strerror(host.errno_value());
  ASSERT_EQ(device.init_fd(m, 115200), hal::IoStatus::Ok) << std::strerror(device.errno_value());
  EXPECT_EQ(host.baud(), 115200u);
  hal::LinuxClock clock;
  ogpoe::sim::FixedTip tip(0.0, 0.0, 0.1);
  ogpoe::sim::SimNdiTracker tracker;
  tracker.init(device, tip, ogpoe::sim::TrackerParams{});
  hal::ndi::NdiTrackerClient client;
  client.init(host, clock, hal::ndi::TrackerConfig{});
  client.start();
  int samples = 0;
  const std::uint64_t deadline = clock.now_ns() + 3000000000ULL;
  while (clock.now_ns() < deadline && samples < 5) {
    client.poll();
    tracker.poll(clock.now_ns());
    hal::ndi::TrackerSample smp;
    if (client.take_sample(smp) && smp.valid) {
      ++samples;
      EXPECT_NEAR(smp.position_m[2], -0.2, 0.005);
    }
    clock.sleep_until_ns(clock.now_ns() + 500000);
  }
  EXPECT_EQ(samples, 5) << hal::ndi::to_string(client.state()) << " / "
                        << hal::ndi::to_string(client.error());
  EXPECT_GT(host.counters().rx_bytes, 0u);
  EXPECT_EQ(host.counters().rx_errors, 0u);
  hal::TermiosSerialPort bad;
  EXPECT_EQ(bad.init("/nonexistent/tty", 115200), hal::IoStatus::Error);
  EXPECT_EQ(bad.errno_value(), ENOENT);
  std::size_t w = 0;
  EXPECT_EQ(bad.write(nullptr, 0, w), hal::IoStatus::Error);
}

TEST(TermiosSerial, RejectsNonStandardBaud) {
  int m = -1;
  int s = -1;
  ASSERT_EQ(hal::open_pty_pair(m, s, nullptr, 0), hal::IoStatus::Ok);
  hal::TermiosSerialPort port;
  EXPECT_EQ(port.init_fd(s, 12345), hal::IoStatus::Error);
  EXPECT_EQ(port.errno_value(), EINVAL);
  ::close(m);
}

TEST(SocketCan, ReportsWhyItCannotOpen) {
  hal::SocketCanBus bus;
  hal::SocketCanConfig cfg{};
  cfg.interface = "ogpoe_none0";
  EXPECT_EQ(bus.init(cfg), hal::IoStatus::Error);
  // Either the kernel has no PF_CAN (this sandbox) or the interface does not exist.
  EXPECT_TRUE(bus.errno_value() == EAFNOSUPPORT || bus.errno_value() == ENODEV)
      << std::strerror(bus.errno_value());
  EXPECT_FALSE(bus.is_open());
  hal::CanFrame f{};
  EXPECT_EQ(bus.send(f), hal::IoStatus::Error);
  cfg.interface = "this-name-is-longer-than-IFNAMSIZ";
  EXPECT_EQ(bus.init(cfg), hal::IoStatus::Error);
  EXPECT_EQ(bus.errno_value(), EINVAL);
}

TEST(SocketCan, LoopbackOnVcanWhenTheKernelHasIt) {
  const int probe = ::socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
  if (probe < 0)
    GTEST_SKIP() << "this kernel has no SocketCAN (" << std::strerror(errno)
                 << "); the HIL test (tests/hil) covers SocketCAN on vcan0";
  ::close(probe);
  hal::SocketCanBus a;
  hal::SocketCanBus b;
  hal::SocketCanConfig cfg{};
  cfg.interface = "vcan0";
  if (a.init(cfg) != hal::IoStatus::Ok)
    GTEST_SKIP() << "no vcan0: " << std::strerror(a.errno_value());
  ASSERT_EQ(b.init(cfg), hal::IoStatus::Ok);
  hal::CanFrame f{};
  f.id = 0x181;
  f.len = 6;
  f.data[5] = 0x7F;
  ASSERT_EQ(a.send(f), hal::IoStatus::Ok);
  hal::CanFrame got{};
  hal::IoStatus st = hal::IoStatus::WouldBlock;
  for (int i = 0; i < 1000 && st == hal::IoStatus::WouldBlock; ++i) {
    st = b.receive(got);
    if (st == hal::IoStatus::WouldBlock) usleep(100);
  }
  ASSERT_EQ(st, hal::IoStatus::Ok);
  EXPECT_EQ(got.id, 0x181u);
  EXPECT_EQ(got.data[5], 0x7F);
  EXPECT_GT(got.timestamp_ns, 0u);
}
