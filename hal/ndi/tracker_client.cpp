#include "ogpoe/hal/ndi/tracker_client.hpp"

namespace ogpoe::hal::ndi {

namespace {
constexpr std::size_t kReadChunk = 256;
constexpr int kMaxReadsPerPoll = 16;  // bounds poll(): at most 4 KiB per call
void hex2(std::uint8_t v, char* out) noexcept {
  constexpr char h[] = "0123456789ABCDEF";
  out[0] = h[v >> 4];
  out[1] = h[v & 0xF];
  out[2] = 0;
}
}  // namespace

const char* to_string(TrackerState s) noexcept {
  switch (s) {
    case TrackerState::Idle:
      return "idle";
    case TrackerState::Initialising:
      return "initialising";
    case TrackerState::Searching:
      return "searching handles";
    case TrackerState::InitHandles:
      return "initialising handles";
    case TrackerState::FindEnable:
      return "finding handles to enable";
    case TrackerState::EnableHandles:
      return "enabling handles";
    case TrackerState::Starting:
      return "starting";
    case TrackerState::Tracking:
      return "tracking";
    case TrackerState::Stopping:
      return "stopping";
    case TrackerState::Error:
      return "error";
  }
  return "unknown";
}

const char* to_string(TrackerError e) noexcept {
  switch (e) {
    case TrackerError::None:
      return "none";
    case TrackerError::Timeout:
      return "timeout";
    case TrackerError::ErrorReply:
      return "ERROR reply";
    case TrackerError::BadReply:
      return "bad reply";
    case TrackerError::NoTools:
      return "no tools";
    case TrackerError::SerialError:
      return "serial error";
  }
  return "unknown";
}

void NdiTrackerClient::init(SerialPort& port, const Clock& clock,
                            const TrackerConfig& config) noexcept {
  port_ = &port;
  clock_ = &clock;
  config_ = config;
  state_ = TrackerState::Idle;
  error_ = TrackerError::None;
  counters_ = {};
  parser_.reset();
}

void NdiTrackerClient::fail(TrackerError e, std::uint8_t code) noexcept {
  state_ = TrackerState::Error;
  error_ = e;
  error_code_ = code;
  waiting_ = false;
}

void NdiTrackerClient::flush_tx() noexcept {
  while (tx_sent_ < tx_len_) {
    std::size_t n = 0;
    const IoStatus st = port_->write(&tx_[tx_sent_], tx_len_ - tx_sent_, n);
    if (st == IoStatus::Error) {
      fail(TrackerError::SerialError);
      return;
    }
    if (st == IoStatus::WouldBlock || n == 0) return;  // rest next poll
    tx_sent_ += n;
  }
}

void NdiTrackerClient::send_command(const char* name, const char* args) noexcept {
  tx_len_ = encode_command(name, args, tx_, sizeof(tx_));
  tx_sent_ = 0;
  waiting_ = true;
  tries_ = 1;
  sent_ns_ = clock_->now_ns();
  ++counters_.commands_sent;
  flush_tx();
}

void NdiTrackerClient::resend() noexcept {
  tx_sent_ = 0;
  ++tries_;
  ++counters_.retries;
  ++counters_.commands_sent;
  sent_ns_ = clock_->now_ns();
  waiting_ = true;
  flush_tx();
}

void NdiTrackerClient::start() noexcept {
  if (port_ == nullptr) return;
  parser_.reset();
  error_ = TrackerError::None;
  error_code_ = 0;
  handle_count_ = 0;
  handle_cursor_ = 0;
  have_frame_ = false;
  tracking_timeouts_ = 0;
  for (std::size_t i = 0; i < kMaxHandles; ++i) {
    samples_[i] = {};
    fresh_[i] = false;
  }
  state_ = TrackerState::Initialising;
  send_command("INIT", "");
}

void NdiTrackerClient::stop() noexcept {
  if (port_ == nullptr) return;
  if (state_ == TrackerState::Tracking) {
    state_ = TrackerState::Stopping;
    send_command("TSTOP", "");
  } else if (state_ != TrackerState::Error) {
    state_ = TrackerState::Idle;
    waiting_ = false;
  }
}

bool NdiTrackerClient::parse_phsr(const Reply& r) noexcept {
  std::uint32_t n = 0;
  if (r.kind != Reply::Kind::Ascii || r.len < 2) return false;
  const char* s = reinterpret_cast<const char*>(r.data);
  if (!parse_hex(s, 2, n) || n > kMaxHandles || r.len != 2 + 5 * n) return false;
  handle_count_ = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint32_t h = 0;
    std::uint32_t st = 0;
    if (!parse_hex(&s[2 + 5 * i], 2, h) || !parse_hex(&s[4 + 5 * i], 3, st)) return false;
    handles_[handle_count_++] = static_cast<std::uint8_t>(h);
  }
  return true;
}

void NdiTrackerClient::on_reply(const Reply& r) noexcept {
  // A binary (BX) reply outside Tracking is one still in flight from before: from the previous
  // session after a restart of the client, or answered after TSTOP. It is not the reply the
  // bring-up waits for; skip it and keep waiting (the timeout and retries still apply).
  if (state_ != TrackerState::Tracking && r.kind == Reply::Kind::Binary) {
    if (state_ != TrackerState::Stopping) ++counters_.bad_replies;
    return;
  }
  if (!waiting_) {
    ++counters_.bad_replies;  // unsolicited (e.g. a late reply after a timeout)
    return;
  }
  waiting_ = false;
  // INIT is the first command after a (re)connect: an ERROR to it is often the tracker's answer
  // to bytes left on the line from before (half a command, a BX of the previous session), not
  // to this INIT. Send it again, within the same retry budget as a timeout.
  if (r.is_error() && state_ == TrackerState::Initialising && tries_ <= config_.max_retries) {
    ++counters_.error_replies;
    resend();
    return;
  }
  if (r.is_error()) {
    ++counters_.error_replies;
    fail(TrackerError::ErrorReply, r.error_code());
    return;
  }
  char hh[3];
  switch (state_) {
    case TrackerState::Initialising:
      if (!r.is("OKAY")) break;
      state_ = TrackerState::Searching;
      send_command("PHSR", "02");
      return;
    case TrackerState::Searching:
      if (!parse_phsr(r)) break;
      handle_cursor_ = 0;
      if (handle_count_ == 0) {
        state_ = TrackerState::FindEnable;
        send_command("PHSR", "03");
      } else {
        state_ = TrackerState::InitHandles;
        hex2(handles_[0], hh);
        send_command("PINIT", hh);
      }
      return;
    case TrackerState::InitHandles:
      if (!r.is("OKAY")) break;
      if (++handle_cursor_ < handle_count_) {
        hex2(handles_[handle_cursor_], hh);
        send_command("PINIT", hh);
      } else {
        state_ = TrackerState::FindEnable;
        send_command("PHSR", "03");
      }
      return;
    case TrackerState::FindEnable:
      if (!parse_phsr(r)) break;
      if (handle_count_ == 0) {
        fail(TrackerError::NoTools);
        return;
      }
      handle_cursor_ = 0;
      state_ = TrackerState::EnableHandles;
      {
        char args[4];
        hex2(handles_[0], args);
        args[2] = 'D';  // dynamic tool
        args[3] = 0;
        send_command("PENA", args);
      }
      return;
    case TrackerState::EnableHandles:
      if (!r.is("OKAY")) break;
      if (++handle_cursor_ < handle_count_) {
        char args[4];
        hex2(handles_[handle_cursor_], args);
        args[2] = 'D';
        args[3] = 0;
        send_command("PENA", args);
      } else {
        state_ = TrackerState::Starting;
        send_command("TSTART", "");
      }
      return;
    case TrackerState::Starting:
      if (!r.is("OKAY")) break;
      state_ = TrackerState::Tracking;
      tracking_timeouts_ = 0;
      return;
    case TrackerState::Stopping:
      if (!r.is("OKAY")) break;
      state_ = TrackerState::Idle;
      return;
    case TrackerState::Tracking: {
      if (r.kind != Reply::Kind::Binary) break;
      BxReply bx{};
      if (decode_bx(r.data, r.len, bx) != BxError::Ok) {
        ++counters_.bad_replies;
        return;  // CRC was fine but the content is not: skip this frame, keep tracking
      }
      tracking_timeouts_ = 0;
      ++counters_.samples;
      const std::uint32_t baud = port_->baud();
      const std::uint64_t span_ns =
          baud > 0 ? static_cast<std::uint64_t>(r.wire_bytes) * 10ULL * 1000000000ULL / baud : 0;
      const std::uint64_t t_ns = chunk_ts_ns_ > span_ns ? chunk_ts_ns_ - span_ns : 0;
      for (std::uint8_t k = 0; k < bx.handle_count; ++k) {
        const HandleRecord& h = bx.handles[k];
        std::size_t slot = kMaxHandles;
        for (std::size_t i = 0; i < handle_count_; ++i)
          if (handles_[i] == h.handle) slot = i;
        if (slot == kMaxHandles || h.status == HandleStatus::Disabled) continue;
        if (slot == 0) {
          if (have_frame_ && h.frame_number == last_frame_) {
            ++counters_.stale_frames;
            continue;
          }
          have_frame_ = true;
          last_frame_ = h.frame_number;
        }
        TrackerSample& s = samples_[slot];
        s.handle = h.handle;
        s.valid = h.status == HandleStatus::Valid;
        s.missing = h.status == HandleStatus::Missing;
        s.port_status = h.port_status;
        s.out_of_volume = (h.port_status & port_status::kOutOfVolume) != 0;
        s.frame_number = h.frame_number;
        s.timestamp_ns = t_ns;
        if (s.valid) {
          for (int i = 0; i < 3; ++i)
            s.position_m[i] = static_cast<double>(h.position_mm[i]) * 1e-3;
          for (int i = 0; i < 4; ++i) s.quaternion[i] = static_cast<double>(h.q[i]);
          s.rms_error_m = static_cast<double>(h.rms_error_mm) * 1e-3;
        }
        if (s.missing) ++counters_.missing_samples;
        if (s.out_of_volume) ++counters_.out_of_volume;
        fresh_[slot] = true;
      }
      return;
    }
    case TrackerState::Idle:
    case TrackerState::Error:
      return;
  }
  ++counters_.bad_replies;
  fail(TrackerError::BadReply);
}

void NdiTrackerClient::poll() noexcept {
  if (port_ == nullptr) return;
  std::uint8_t buf[kReadChunk];
  for (int k = 0; k < kMaxReadsPerPoll; ++k) {
    SerialChunk chunk{};
    const IoStatus st = port_->read(buf, sizeof(buf), chunk);
    if (st == IoStatus::Error) {
      fail(TrackerError::SerialError);
      return;
    }
    if (st != IoStatus::Ok) break;
    chunk_ts_ns_ = chunk.timestamp_ns;
    parser_.feed(buf, chunk.bytes);
    while (parser_.next(reply_)) on_reply(reply_);
  }
  if (state_ == TrackerState::Idle || state_ == TrackerState::Error) return;
  const std::uint64_t now = clock_->now_ns();
  if (waiting_ &&
      now - sent_ns_ > static_cast<std::uint64_t>(config_.reply_timeout_ms) * 1000000ULL) {
    ++counters_.timeouts;
    if (state_ == TrackerState::Tracking) {
      if (++tracking_timeouts_ >= config_.max_tracking_timeouts) {
        fail(TrackerError::Timeout);
        return;
      }
      resend();
    } else if (tries_ > config_.max_retries) {
      fail(TrackerError::Timeout);
      return;
    } else {
      resend();
    }
  }
  flush_tx();
  if (state_ == TrackerState::Tracking && !waiting_ &&
      now - last_bx_ns_ >= static_cast<std::uint64_t>(config_.poll_period_us) * 1000ULL) {
    last_bx_ns_ = now;
    send_command("BX", "0001");
  }
}

bool NdiTrackerClient::take_sample(TrackerSample& out, std::size_t i) noexcept {
  if (i >= handle_count_ || !fresh_[i]) return false;
  out = samples_[i];
  fresh_[i] = false;
  return true;
}

}  // namespace ogpoe::hal::ndi
