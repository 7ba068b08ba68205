#include "ogpoe/hal/can_error.hpp"

namespace ogpoe::hal {

namespace {
void enter(CanBusStatus& s, CanBusState next, CanCounters& c) noexcept {
  if (s.state == next) return;
  switch (next) {
    case CanBusState::BusOff:
      ++c.bus_off;
      break;
    case CanBusState::ErrorPassive:
      ++c.error_passive;
      break;
    case CanBusState::ErrorWarning:
      ++c.error_warning;
      break;
    case CanBusState::ErrorActive:
      break;
  }
  s.state = next;
}
}  // namespace

bool decode_can_error_frame(std::uint32_t can_id, const std::uint8_t* data, std::size_t len,
                            std::uint64_t timestamp_ns, CanBusStatus& status,
                            CanCounters& counters) noexcept {
  namespace e = linux_can_err;
  if ((can_id & e::kFlag) == 0) return false;
  std::uint8_t d[8] = {};
  const std::size_t n = len < 8 ? len : 8;
  for (std::size_t i = 0; data != nullptr && i < n; ++i) d[i] = data[i];
  const std::uint32_t cls = can_id & e::kMask;

  ++counters.error_frames;
  std::uint32_t bits = 0;
  if (cls & e::kTxTimeout) {
    bits |= can_error::kTxTimeout;
    ++counters.tx_timeouts;
  }
  if (cls & e::kLostArb) {
    bits |= can_error::kLostArbitration;
    ++counters.lost_arbitration;
  }
  if (cls & e::kProt) {
    bits |= can_error::kProtocol;
    ++counters.protocol_violations;
  }
  if (cls & e::kTrx) bits |= can_error::kTransceiver;
  if (cls & e::kAck) {
    bits |= can_error::kNoAck;
    ++counters.no_ack;
  }
  if (cls & e::kBusError) bits |= can_error::kBusError;
  if (cls & e::kCrtl) {
    bits |= can_error::kController;
    ++counters.controller_problems;
    const std::uint8_t c = d[1];
    // Worst reported condition wins; "active" only when nothing worse is in the same frame.
    if (c & (e::kCrtlRxPassive | e::kCrtlTxPassive)) {
      if (status.state != CanBusState::BusOff) enter(status, CanBusState::ErrorPassive, counters);
    } else if (c & (e::kCrtlRxWarning | e::kCrtlTxWarning)) {
      if (status.state != CanBusState::BusOff) enter(status, CanBusState::ErrorWarning, counters);
    } else if (c & e::kCrtlActive) {
      if (status.state != CanBusState::BusOff) enter(status, CanBusState::ErrorActive, counters);
    }
    if (c & (e::kCrtlRxOverflow | e::kCrtlTxOverflow)) ++counters.rx_overflow;
  }
  if (cls & e::kBusOff) {
    bits |= can_error::kBusOff;
    enter(status, CanBusState::BusOff, counters);
  }
  if (cls & e::kRestarted) {
    bits |= can_error::kRestarted;
    ++counters.restarts;
    enter(status, CanBusState::ErrorActive, counters);
  }
  status.last_error = bits;
  status.controller = d[1];
  status.protocol = d[2];
  if (cls & e::kCnt) {
    status.tx_error_count = d[6];
    status.rx_error_count = d[7];
  }
  status.last_error_ns = timestamp_ns;
  return true;
}

}  // namespace ogpoe::hal
