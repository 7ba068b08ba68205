#include "ogpoe/hal/sim_can.hpp"

#include "ogpoe/hal/can_error.hpp"

namespace ogpoe::hal {

IoStatus SimCanPort::send(const CanFrame& frame) noexcept {
  if (net_ == nullptr) {
    ++counters_.tx_errors;
    return IoStatus::Error;
  }
  return net_->transmit(*this, frame);
}

IoStatus SimCanPort::receive(CanFrame& out) noexcept {
  if (net_ == nullptr) return IoStatus::Error;
  std::lock_guard<std::mutex> lock(net_->mutex_);
  if (count_ == 0) return IoStatus::WouldBlock;
  out = ring_[head_];
  head_ = (head_ + 1) % kRxCapacity;
  --count_;
  ++counters_.rx_frames;
  return IoStatus::Ok;
}

CanBusStatus SimCanPort::status() const noexcept {
  if (net_ == nullptr) return status_;
  std::lock_guard<std::mutex> lock(net_->mutex_);
  return status_;
}

std::size_t SimCanPort::pending() const noexcept {
  if (net_ == nullptr) return 0;
  std::lock_guard<std::mutex> lock(net_->mutex_);
  return count_;
}

bool SimCanPort::push_rx(const CanFrame& f) noexcept {
  if (count_ == kRxCapacity) {
    ++counters_.rx_overflow;
    return false;
  }
  ring_[(head_ + count_) % kRxCapacity] = f;
  ++count_;
  return true;
}

SimCanPort* SimCanNetwork::attach() noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  if (used_ == kMaxPorts) return nullptr;
  SimCanPort& p = ports_[used_++];
  p.net_ = this;
  p.attached_ = true;
  return &p;
}

IoStatus SimCanNetwork::transmit(SimCanPort& from, const CanFrame& frame) noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  if (frame.len > CanFrame::kMaxDataLen) {
    ++from.counters_.tx_errors;
    return IoStatus::Error;
  }
  if (from.status_.state == CanBusState::BusOff) {
    ++from.counters_.tx_errors;
    return IoStatus::Error;
  }
  if (from.tx_blocked_) {
    ++from.counters_.tx_would_block;
    return IoStatus::WouldBlock;
  }
  ++from.counters_.tx_frames;
  if (drop_ > 0) {
    --drop_;
    return IoStatus::Ok;  // accepted by the controller, lost on the wire
  }
  CanFrame f = frame;
  f.timestamp_ns = clock_.now_ns();
  ++carried_;
  for (std::size_t i = 0; i < used_; ++i) {
    SimCanPort& p = ports_[i];
    if (&p == &from || p.status_.state == CanBusState::BusOff) continue;
    p.push_rx(f);
  }
  return IoStatus::Ok;
}

void SimCanNetwork::inject_error_frame(SimCanPort& port, std::uint32_t can_id,
                                       const std::uint8_t (&data)[8]) noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  decode_can_error_frame(can_id, data, 8, clock_.now_ns(), port.status_, port.counters_);
}

void SimCanNetwork::inject_bus_off(SimCanPort& port) noexcept {
  const std::uint8_t d[8] = {};
  inject_error_frame(port, linux_can_err::kFlag | linux_can_err::kBusOff, d);
}

void SimCanNetwork::restart(SimCanPort& port) noexcept {
  const std::uint8_t d[8] = {};
  inject_error_frame(port, linux_can_err::kFlag | linux_can_err::kRestarted, d);
}

void SimCanNetwork::set_tx_blocked(SimCanPort& port, bool blocked) noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  port.tx_blocked_ = blocked;
}

void SimCanNetwork::drop_next(std::size_t n) noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  drop_ += n;
}

std::uint64_t SimCanNetwork::frames_carried() const noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  return carried_;
}

}  // namespace ogpoe::hal
