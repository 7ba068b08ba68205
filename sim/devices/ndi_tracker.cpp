#include "ogpoe/sim/ndi_tracker.hpp"

#include <cmath>
#include <cstring>

namespace ogpoe::sim {

namespace ndi = hal::ndi;

namespace {
// Error codes of the NDI API error table as used here: 01 invalid command, 04 CRC mismatch,
// 0C invalid operation in the current mode. The client treats any ERRORxx as a failure.
constexpr const char* kErrInvalidCommand = "ERROR01";
constexpr const char* kErrBadCrc = "ERROR04";
constexpr const char* kErrWrongMode = "ERROR0C";
constexpr const char* kErrBadParameter = "ERROR02";
}  // namespace

void SimNdiTracker::init(hal::SerialPort& port, TipSource& tip, const TrackerParams& p) noexcept {
  port_ = &port;
  tip_ = &tip;
  p_ = p;
  rng_ = p.seed;
  line_len_ = 0;
  out_len_ = 0;
  initialised_ = handle_initialised_ = handle_enabled_ = tracking_ = false;
  frame_ = 0;
  have_measurement_ = false;
}

std::uint64_t SimNdiTracker::next_u64() noexcept {  // splitmix64: portable, deterministic
  std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double SimNdiTracker::gaussian() noexcept {  // Box-Muller
  const double u1 = (static_cast<double>(next_u64() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

void SimNdiTracker::measure(std::uint64_t t_ns) noexcept {
  ++frame_;
  double tip_m[3] = {};
  visible_ = tip_->tip_position_m(t_ns, tip_m);
  const double sigma_m = p_.noise_rms_m / std::sqrt(3.0);
  in_volume_ = true;
  for (int i = 0; i < 3; ++i) {
    truth_m_[i] = tip_m[i] + p_.base_in_tracker_m[i];
    in_volume_ =
        in_volume_ && truth_m_[i] >= p_.volume_min_m[i] && truth_m_[i] <= p_.volume_max_m[i];
    measured_mm_[i] = static_cast<float>((truth_m_[i] + sigma_m * gaussian()) * 1e3);
  }
  const double u = static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
  if (u < p_.dropout_probability) visible_ = false;
  have_measurement_ = true;
}

void SimNdiTracker::flush() noexcept {
  std::size_t sent = 0;
  while (sent < out_len_) {
    std::size_t n = 0;
    if (port_->write(&out_[sent], out_len_ - sent, n) != hal::IoStatus::Ok || n == 0) break;
    sent += n;
  }
  if (sent > 0) {
    std::memmove(out_, &out_[sent], out_len_ - sent);
    out_len_ -= sent;
  }
}

void SimNdiTracker::reply_bytes(const std::uint8_t* data, std::size_t n) noexcept {
  while (garbage_ > 0 && out_len_ < sizeof(out_)) {
    --garbage_;
    // Noise that sometimes looks like a frame start, to exercise resynchronisation.
    const std::uint64_t r = next_u64();
    std::uint8_t b = static_cast<std::uint8_t>(r & 0xFF);
    if ((r >> 8) % 7 == 0) b = ndi::kBinaryStart0;
    if ((r >> 8) % 7 == 1) b = ndi::kBinaryStart1;
    out_[out_len_++] = b;
  }
  if (out_len_ + n > sizeof(out_)) return;  // line congested: the reply is lost (timeout)
  std::memcpy(&out_[out_len_], data, n);
  if (corrupt_mask_ != 0 && corrupt_offset_ < n) {
    out_[out_len_ + corrupt_offset_] ^= corrupt_mask_;
    corrupt_mask_ = 0;
  }
  out_len_ += n;
}

void SimNdiTracker::reply_ascii(const char* text) noexcept {
  std::uint8_t buf[ndi::kMaxAsciiBytes + 8];
  const std::size_t n = ndi::encode_ascii_reply(text, buf, sizeof(buf));
  reply_bytes(buf, n);
}

void SimNdiTracker::execute(const char* line, std::size_t len) noexcept {
  ++commands_;
  // "<NAME>:<args><CRC4>" (CRC checked) or "<NAME> <args>" (no CRC).
  std::size_t name_len = 0;
  while (name_len < len && line[name_len] >= 'A' && line[name_len] <= 'Z') ++name_len;
  const char* args = "";
  std::size_t args_len = 0;
  if (name_len < len && line[name_len] == ':') {
    if (len < name_len + 5) {
      reply_ascii(kErrBadCrc);
      ++bad_crc_;
      return;
    }
    std::uint32_t crc = 0;
    if (!ndi::parse_hex(&line[len - 4], 4, crc) ||
        ndi::crc16(reinterpret_cast<const std::uint8_t*>(line), len - 4) != crc) {
      ++bad_crc_;
      reply_ascii(kErrBadCrc);
      return;
    }
    args = &line[name_len + 1];
    args_len = len - 4 - name_len - 1;
  } else if (name_len < len && line[name_len] == ' ') {
    args = &line[name_len + 1];
    args_len = len - name_len - 1;
  } else if (name_len != len) {
    reply_ascii(kErrInvalidCommand);
    return;
  }
  auto is = [&](const char* n) noexcept {
    return std::strlen(n) == name_len && std::memcmp(line, n, name_len) == 0;
  };
  char hh[3] = {};
  auto arg_handle_ok = [&]() noexcept {
    std::uint32_t h = 0;
    return args_len >= 2 && ndi::parse_hex(args, 2, h) && h == p_.handle;
  };
  const char hex[] = "0123456789ABCDEF";
  hh[0] = hex[p_.handle >> 4];
  hh[1] = hex[p_.handle & 0xF];
  if (is("INIT")) {
    initialised_ = true;
    tracking_ = false;
    handle_initialised_ = handle_enabled_ = false;
    reply_ascii("OKAY");
  } else if (is("PHSR")) {
    std::uint32_t opt = 0;
    if (!initialised_) {
      reply_ascii(kErrWrongMode);
      return;
    }
    if (args_len != 0 && (args_len != 2 || !ndi::parse_hex(args, 2, opt) || opt > 4)) {
      reply_ascii(kErrBadParameter);
      return;
    }
    bool listed = false;
    switch (opt) {
      case 0:
        listed = true;
        break;
      case 2:
        listed = !handle_initialised_;
        break;
      case 3:
        listed = handle_initialised_ && !handle_enabled_;
        break;
      case 4:
        listed = handle_enabled_;
        break;
      default:
        listed = false;
        break;
    }
    char text[16];
    if (listed) {
      const unsigned st =
          0x001U | (handle_initialised_ ? 0x010U : 0U) | (handle_enabled_ ? 0x020U : 0U);
      text[0] = '0';
      text[1] = '1';
      text[2] = hh[0];
      text[3] = hh[1];
      text[4] = hex[(st >> 8) & 0xF];
      text[5] = hex[(st >> 4) & 0xF];
      text[6] = hex[st & 0xF];
      text[7] = 0;
    } else {
      text[0] = '0';
      text[1] = '0';
      text[2] = 0;
    }
    reply_ascii(text);
  } else if (is("PINIT")) {
    if (!initialised_ || tracking_) return reply_ascii(kErrWrongMode);
    if (!arg_handle_ok()) return reply_ascii(kErrBadParameter);
    handle_initialised_ = true;
    reply_ascii("OKAY");
  } else if (is("PENA")) {
    if (!handle_initialised_ || tracking_) return reply_ascii(kErrWrongMode);
    if (!arg_handle_ok() || args_len != 3 || (args[2] != 'D' && args[2] != 'S' && args[2] != 'B'))
      return reply_ascii(kErrBadParameter);
    handle_enabled_ = true;
    reply_ascii("OKAY");
  } else if (is("TSTART")) {
    if (!initialised_) return reply_ascii(kErrWrongMode);
    tracking_ = true;
    reply_ascii("OKAY");
  } else if (is("TSTOP")) {
    if (!tracking_) return reply_ascii(kErrWrongMode);
    tracking_ = false;
    reply_ascii("OKAY");
  } else if (is("BX")) {
    std::uint32_t opt = 1;
    if (!tracking_) return reply_ascii(kErrWrongMode);
    if (args_len != 0 && (args_len != 4 || !ndi::parse_hex(args, 4, opt) || opt != 0x0001))
      return reply_ascii(kErrBadParameter);
    ndi::BxReply bx{};
    bx.handle_count = 1;
    ndi::HandleRecord& h = bx.handles[0];
    h.handle = p_.handle;
    if (!handle_enabled_) {
      h.status = ndi::HandleStatus::Disabled;
    } else {
      const bool valid = have_measurement_ && visible_ && in_volume_;
      h.status = valid ? ndi::HandleStatus::Valid : ndi::HandleStatus::Missing;
      h.port_status = ndi::port_status::kOccupied | ndi::port_status::kInitialized |
                      ndi::port_status::kEnabled |
                      (in_volume_ ? 0U : ndi::port_status::kOutOfVolume);
      h.frame_number = frame_;
      if (valid) {
        for (int i = 0; i < 3; ++i) h.position_mm[i] = measured_mm_[i];
        h.rms_error_mm = static_cast<float>(p_.rms_error_mm);
      }
    }
    std::uint8_t buf[ndi::kMaxBodyBytes + 16];
    reply_bytes(buf, ndi::encode_bx(bx, buf, sizeof(buf)));
  } else {
    reply_ascii(kErrInvalidCommand);
  }
}

void SimNdiTracker::poll(std::uint64_t now_ns) noexcept {
  if (port_ == nullptr) return;
  if (tracking_) {
    const std::uint64_t period_ns = static_cast<std::uint64_t>(1e9 / p_.update_rate_hz);
    if (!have_measurement_ || now_ns >= next_measure_ns_) {
      measure(now_ns);
      next_measure_ns_ = now_ns + period_ns;
    }
  }
  std::uint8_t buf[256];
  for (int k = 0; k < 16; ++k) {
    hal::SerialChunk c{};
    if (port_->read(buf, sizeof(buf), c) != hal::IoStatus::Ok) break;
    for (std::size_t i = 0; i < c.bytes; ++i) {
      const char ch = static_cast<char>(buf[i]);
      if (ch == '\r') {
        if (!unresponsive_ && line_len_ > 0) execute(line_, line_len_);
        line_len_ = 0;
      } else if (line_len_ < hal::ndi::kMaxAsciiBytes) {
        line_[line_len_++] = ch;
      } else {
        line_len_ = 0;  // over-long line: discard (the client will time out)
      }
    }
  }
  flush();
}

}  // namespace ogpoe::sim
