// Client for an NDI Aurora-like electromagnetic tracker on a SerialPort: brings the system up
// (INIT, PHSR, PINIT, PENA, TSTART), then polls BX 0x0001 and delivers CRC-checked samples in
// SI units with edge timestamps. Non-blocking: poll() is called every control cycle; one
// command is in flight at a time, with a reply timeout and retries. Never allocates.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/clock.hpp"
#include "ogpoe/hal/ndi/protocol.hpp"
#include "ogpoe/hal/serial_port.hpp"

namespace ogpoe::hal::ndi {

struct TrackerConfig {
  std::uint32_t reply_timeout_ms = 200;  ///< per command; INIT may take ~100 ms on Aurora
  std::uint8_t max_retries = 3;          ///< re-sends of a timed-out command before Error
  /// Consecutive BX timeouts while tracking before the client gives up (Error: Timeout).
  std::uint16_t max_tracking_timeouts = 10;
  std::uint32_t poll_period_us = 0;  ///< min time between BX requests (0: as fast as replies)
};

enum class TrackerState : std::uint8_t {
  Idle,
  Initialising,   ///< INIT sent
  Searching,      ///< PHSR 02: handles needing initialisation
  InitHandles,    ///< PINIT per handle
  FindEnable,     ///< PHSR 03: handles needing enabling
  EnableHandles,  ///< PENA per handle (dynamic)
  Starting,       ///< TSTART sent
  Tracking,       ///< BX polling
  Stopping,       ///< TSTOP sent
  Error,          ///< see error()
};
const char* to_string(TrackerState s) noexcept;

enum class TrackerError : std::uint8_t {
  None,
  Timeout,      ///< no valid reply within reply_timeout after all retries
  ErrorReply,   ///< the tracker answered ERRORxx (code in error_code())
  BadReply,     ///< unexpected reply content (e.g. PHSR malformed, BX undecodable)
  NoTools,      ///< no handle found after initialisation
  SerialError,  ///< the port reported Error
};
const char* to_string(TrackerError e) noexcept;

/// One tool measurement in SI units.
struct TrackerSample {
  std::uint8_t handle = 0;
  bool valid = false;                           ///< transform present (handle status Valid)
  bool missing = false;                         ///< tool not seen (handle status Missing)
  bool out_of_volume = false;                   ///< port status: outside the characterised volume
  double position_m[3] = {};                    ///< tool origin in the tracker frame [m]
  double quaternion[4] = {1.0, 0.0, 0.0, 0.0};  ///< q0 qx qy qz
  double rms_error_m = 0.0;
  std::uint32_t port_status = 0;
  std::uint32_t frame_number = 0;
  /// Monotonic [ns] lower bound of when the reply started arriving (read time minus the
  /// reply's transmission time at the line rate): the bound closest to the measurement.
  std::uint64_t timestamp_ns = 0;
};

struct TrackerCounters {
  std::uint64_t commands_sent = 0;
  std::uint64_t samples = 0;   ///< BX replies decoded
  std::uint64_t timeouts = 0;  ///< replies that did not come in time
  std::uint64_t retries = 0;
  std::uint64_t error_replies = 0;
  std::uint64_t bad_replies = 0;      ///< CRC-valid but undecodable / unexpected
  std::uint64_t stale_frames = 0;     ///< BX with a frame number already delivered
  std::uint64_t missing_samples = 0;  ///< samples with the tool missing
  std::uint64_t out_of_volume = 0;
};

class NdiTrackerClient {
 public:
  /// Binds port and clock (must outlive the client). Context: init-only.
  void init(SerialPort& port, const Clock& clock, const TrackerConfig& config) noexcept;
  /// Starts the bring-up sequence (from Idle, Error or after stop()).
  void start() noexcept;
  /// TSTOP (tracking ends after the OKAY).
  void stop() noexcept;
  /// Reads available bytes, parses replies, advances the state machine, handles timeouts,
  /// sends the next command. RT-safe: O(bytes read), bounded by the parser buffer.
  void poll() noexcept;

  /// Takes the newest sample of handle slot `i` (0 = first tool) if it arrived since the last
  /// take. False if nothing new.
  bool take_sample(TrackerSample& out, std::size_t i = 0) noexcept;
  /// The newest sample of slot i, new or not.
  const TrackerSample& latest(std::size_t i = 0) const noexcept {
    return samples_[i < kMaxHandles ? i : 0];
  }

  TrackerState state() const noexcept { return state_; }
  bool tracking() const noexcept { return state_ == TrackerState::Tracking; }
  TrackerError error() const noexcept { return error_; }
  std::uint8_t error_code() const noexcept { return error_code_; }
  std::size_t tool_count() const noexcept { return handle_count_; }
  std::uint8_t handle(std::size_t i) const noexcept { return handles_[i < kMaxHandles ? i : 0]; }
  const TrackerCounters& counters() const noexcept { return counters_; }
  const ParserCounters& parser_counters() const noexcept { return parser_.counters(); }

 private:
  void send_command(const char* name, const char* args) noexcept;
  void resend() noexcept;
  void on_reply(const Reply& r) noexcept;
  void fail(TrackerError e, std::uint8_t code = 0) noexcept;
  bool parse_phsr(const Reply& r) noexcept;
  void next_after_handles() noexcept;
  void flush_tx() noexcept;

  SerialPort* port_ = nullptr;
  const Clock* clock_ = nullptr;
  TrackerConfig config_{};
  TrackerState state_ = TrackerState::Idle;
  TrackerError error_ = TrackerError::None;
  std::uint8_t error_code_ = 0;
  ReplyParser parser_{};
  Reply reply_{};
  std::uint8_t tx_[kMaxAsciiBytes + 8] = {};
  std::size_t tx_len_ = 0;
  std::size_t tx_sent_ = 0;
  std::size_t tx_cmd_len_ = 0;
  bool waiting_ = false;
  std::uint64_t sent_ns_ = 0;
  std::uint64_t last_bx_ns_ = 0;
  std::uint8_t tries_ = 0;
  std::uint16_t tracking_timeouts_ = 0;
  std::uint8_t handles_[kMaxHandles] = {};
  std::size_t handle_count_ = 0;
  std::size_t handle_cursor_ = 0;
  TrackerSample samples_[kMaxHandles]{};
  bool fresh_[kMaxHandles] = {};
  std::uint32_t last_frame_ = 0;
  bool have_frame_ = false;
  std::uint64_t chunk_ts_ns_ = 0;
  TrackerCounters counters_{};
};

}  // namespace ogpoe::hal::ndi
