// Fuzz target: CANopen frame decoding, the SocketCAN error-frame decoder, the CiA 402 master
// and a simulated drive fed arbitrary frames. Input: a sequence of 14-byte records
// (id: 4 LE, flags: 1, len: 1, data: 8). Properties: no crash/UB, decode() is total and
// consistent with the encoders, the master's state stays valid.
#include <cstring>

#include "fuzz_entry.hpp"
#include "ogpoe/hal/can_error.hpp"
#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/hal/null.hpp"
#include "ogpoe/sim/cia402_drive.hpp"

namespace co = ogpoe::hal::canopen;
namespace hal = ogpoe::hal;

namespace {
constexpr std::size_t kRecord = 14;

hal::CanFrame frame_at(const std::uint8_t* p) noexcept {
  hal::CanFrame f{};
  f.id = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  f.flags = static_cast<std::uint8_t>(p[4] & 0x3);
  f.len = p[5];  // may be > 8: decode() must reject it without reading past data[]
  std::memcpy(f.data, p + 6, 8);
  if (!f.extended()) f.id &= 0x7FF;
  return f;
}

/// Replays the fuzz frames as the master's received traffic.
class ReplayBus final : public hal::CanBus {
 public:
  ReplayBus(const std::uint8_t* d, std::size_t n) noexcept : d_(d), n_(n) {}
  hal::IoStatus send(const hal::CanFrame& f) noexcept override {
    last_sent_ = f;
    ++counters_.tx_frames;
    return hal::IoStatus::Ok;
  }
  hal::IoStatus receive(hal::CanFrame& out) noexcept override {
    if (off_ + kRecord > n_ || budget_ == 0) return hal::IoStatus::WouldBlock;
    out = frame_at(d_ + off_);
    out.len = static_cast<std::uint8_t>(out.len > 8 ? 8 : out.len);  // the bus never gives more
    off_ += kRecord;
    --budget_;
    return hal::IoStatus::Ok;
  }
  hal::CanBusStatus status() const noexcept override { return {}; }
  const hal::CanCounters& counters() const noexcept override { return counters_; }
  void allow(std::size_t frames) noexcept { budget_ = frames; }
  bool done() const noexcept { return off_ + kRecord > n_; }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t off_ = 0;
  std::size_t budget_ = 0;
  hal::CanFrame last_sent_{};
  hal::CanCounters counters_{};
};
}  // namespace

OGPOE_FUZZ_TARGET(ogpoe_fuzz_canopen) {
  hal::NullCanBus sink;
  ogpoe::sim::SimCia402Drive drive;
  ogpoe::sim::DriveParams dp{};
  dp.node_id = 3;
  drive.configure(dp);
  drive.tick(0, sink);
  hal::CanBusStatus st{};
  hal::CanCounters cnt{};
  for (std::size_t off = 0; off + kRecord <= size; off += kRecord) {
    const hal::CanFrame f = frame_at(data + off);
    const co::Message m = co::decode(f);
    if (f.len > 8) OGPOE_FUZZ_CHECK(m.kind == co::MessageKind::Invalid);
    if (m.kind == co::MessageKind::Invalid) OGPOE_FUZZ_CHECK(m.error != nullptr);
    if (m.kind == co::MessageKind::Tpdo1) {
      const hal::CanFrame e = co::make_tpdo1(m.node_id, m.word, m.position_counts);
      OGPOE_FUZZ_CHECK(e.id == f.id && e.len == f.len && std::memcmp(e.data, f.data, 6) == 0);
    }
    if (m.kind == co::MessageKind::Heartbeat) {
      const hal::CanFrame e = co::make_heartbeat(m.node_id, m.nmt_state);
      OGPOE_FUZZ_CHECK(e.id == f.id && e.data[0] == f.data[0]);
    }
    (void)co::decode_statusword(static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8)));
    (void)co::emcy_text(static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8)));
    // Error-frame decoder: any id with the error flag, any payload length.
    hal::decode_can_error_frame(f.id | (data[off + 4] & 0x80 ? hal::linux_can_err::kFlag : 0U),
                                f.data, f.len, off, st, cnt);
    // A simulated drive must survive any frame (its SDO server, NMT and PDO handling).
    hal::CanFrame g = f;
    if (g.len > 8) g.len = 8;
    drive.on_frame(g, off * 1000, sink);
    drive.tick(off * 1000, sink);
  }
  // The master consuming the frames as its bus traffic, a few per cycle, time advancing.
  ReplayBus bus(data, size);
  hal::ManualClock clock(1);
  static co::Cia402Master master;
  if (!master.init(bus, clock, co::MasterConfig{})) std::abort();
  master.start();
  for (int cycle = 0; cycle < 4096 && !bus.done(); ++cycle) {
    bus.allow(size > 0 ? static_cast<std::size_t>(data[0] % 8) + 1 : 1);
    master.cycle();
    clock.advance_ns(1000000);
    OGPOE_FUZZ_CHECK(static_cast<int>(master.state()) <=
                     static_cast<int>(co::MasterState::Faulted));
  }
  for (std::size_t j = 0; j < master.joint_count(); ++j) (void)master.joint(j).actual_unit;
  return 0;
}
