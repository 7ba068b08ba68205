#include "ogpoe/hal/sim_serial.hpp"

namespace ogpoe::hal {

SimSerialLink::SimSerialLink(const Clock& clock, std::uint32_t baud) noexcept
    : clock_(clock), baud_(baud) {
  for (int s = 0; s < 2; ++s) {
    ends_[static_cast<std::size_t>(s)].link_ = this;
    ends_[static_cast<std::size_t>(s)].side_ = s;
  }
}

void SimSerialLink::corrupt_next_byte(const SimSerialEnd& from, std::uint8_t mask) noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  rings_[static_cast<std::size_t>(from.side_)].corrupt_mask = mask;
}

void SimSerialLink::clear() noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  for (Ring& r : rings_) {
    r.head = 0;
    r.count = 0;
  }
}

IoStatus SimSerialEnd::write(const std::uint8_t* data, std::size_t len,
                             std::size_t& written) noexcept {
  written = 0;
  if (link_ == nullptr) {
    ++counters_.tx_errors;
    return IoStatus::Error;
  }
  if (len == 0) return IoStatus::Ok;
  std::lock_guard<std::mutex> lock(link_->mutex_);
  SimSerialLink::Ring& r = link_->rings_[static_cast<std::size_t>(side_)];
  while (written < len && r.count < SimSerialLink::kCapacity) {
    std::uint8_t b = data[written];
    if (r.corrupt_mask != 0) {
      b = static_cast<std::uint8_t>(b ^ r.corrupt_mask);
      r.corrupt_mask = 0;
    }
    r.bytes[(r.head + r.count) % SimSerialLink::kCapacity] = b;
    ++r.count;
    ++written;
  }
  if (written == 0) {
    ++counters_.tx_would_block;
    return IoStatus::WouldBlock;
  }
  counters_.tx_bytes += written;
  return IoStatus::Ok;
}

IoStatus SimSerialEnd::read(std::uint8_t* out, std::size_t capacity, SerialChunk& chunk) noexcept {
  chunk = {};
  if (link_ == nullptr) {
    ++counters_.rx_errors;
    return IoStatus::Error;
  }
  std::lock_guard<std::mutex> lock(link_->mutex_);
  SimSerialLink::Ring& r = link_->rings_[static_cast<std::size_t>(1 - side_)];
  if (r.count == 0 || capacity == 0) return IoStatus::WouldBlock;
  std::size_t n = 0;
  while (n < capacity && r.count > 0) {
    out[n++] = r.bytes[r.head];
    r.head = (r.head + 1) % SimSerialLink::kCapacity;
    --r.count;
  }
  chunk.bytes = n;
  chunk.timestamp_ns = link_->clock_.now_ns();
  counters_.rx_bytes += n;
  return IoStatus::Ok;
}

std::uint32_t SimSerialEnd::baud() const noexcept {
  return link_ ? link_->baud_ : 0;
}

}  // namespace ogpoe::hal
