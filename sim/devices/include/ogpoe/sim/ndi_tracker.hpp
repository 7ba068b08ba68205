// Simulated NDI Aurora-like electromagnetic tracker on a hal::SerialPort. It executes the
// combined-API subset the client uses (INIT, PHSR, PINIT, PENA, TSTART, TSTOP, BX 0001) with
// CRC-checked commands, measures one 6-DOF sensor at the Aurora's 40 Hz update rate, and
// answers BX with the newest measurement. The sensor position comes from a TipSource (the
// CTR simulation in sim/ctr, or a test trajectory).
//
// Noise model: isotropic Gaussian with a 3-D RMS of 0.48 mm, the NDI Aurora 6DOF sensor
// position accuracy specification in the cube measurement volume (NDI Aurora technical
// specifications: 0.48 mm RMS, 6DOF, cube volume), i.e. sigma = 0.48 mm / sqrt(3) per axis.
// Faults on demand: dropouts (tool reported missing), out-of-volume, corrupted or garbage
// bytes on the line, an unresponsive tracker (timeouts).
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/ndi/protocol.hpp"
#include "ogpoe/hal/serial_port.hpp"

namespace ogpoe::sim {

/// Where the tracked sensor (the robot tip) is. Implemented by the robot simulation.
class TipSource {
 public:
  virtual ~TipSource() = default;
  /// Writes the tip position [m] in the robot base frame at time t_ns; false if the tip is
  /// not available (the sensor is then reported missing).
  virtual bool tip_position_m(std::uint64_t t_ns, double position_m[3]) noexcept = 0;
};

/// A fixed point (tests) — also a handy default.
class FixedTip final : public TipSource {
 public:
  FixedTip(double x_m, double y_m, double z_m) noexcept : p_{x_m, y_m, z_m} {}
  bool tip_position_m(std::uint64_t, double position_m[3]) noexcept override {
    for (int i = 0; i < 3; ++i) position_m[i] = p_[i];
    return true;
  }
  void set(double x_m, double y_m, double z_m) noexcept {
    p_[0] = x_m;
    p_[1] = y_m;
    p_[2] = z_m;
  }

 private:
  double p_[3];
};

struct TrackerParams {
  std::uint8_t handle = 0x0A;    ///< port handle of the sensor (Aurora hands out 0A, 0B, ...)
  double update_rate_hz = 40.0;  ///< Aurora measurement rate
  double noise_rms_m = 0.48e-3;  ///< 3-D RMS position noise (spec value, see above)
  double rms_error_mm = 0.3;     ///< the fit RMS error the tracker reports per sample
  /// Robot base origin in the tracker frame [m]: the field generator sits beside the robot
  /// and the cube volume starts 50 mm in front of it (z < 0).
  double base_in_tracker_m[3] = {0.0, 0.0, -0.3};
  /// Characterised volume (Aurora planar FG cube: 500 mm edge, z from -50 to -550 mm).
  double volume_min_m[3] = {-0.25, -0.25, -0.55};
  double volume_max_m[3] = {0.25, 0.25, -0.05};
  double dropout_probability = 0.0;  ///< per measurement: sensor reported missing
  std::uint64_t seed = 0x5EED;
};

class SimNdiTracker {
 public:
  /// `port` is the tracker's end of the line; `tip` must outlive the tracker.
  void init(hal::SerialPort& port, TipSource& tip, const TrackerParams& p) noexcept;
  /// Reads commands, updates the measurement at the update rate, writes replies. Never blocks.
  void poll(std::uint64_t now_ns) noexcept;

  // --- fault injection ---------------------------------------------------------------------
  /// XORs byte `offset` of the next reply with `mask` (CRC then fails at the client).
  void corrupt_next_reply(std::size_t offset, std::uint8_t mask) noexcept {
    corrupt_offset_ = offset;
    corrupt_mask_ = mask;
  }
  /// Writes `n` garbage bytes (deterministic pseudo-random, may contain 0xC4 0xA5) before the
  /// next reply.
  void inject_garbage(std::size_t n) noexcept { garbage_ = n; }
  /// Stops answering (commands are read and dropped).
  void set_unresponsive(bool on) noexcept { unresponsive_ = on; }
  void set_dropout_probability(double p) noexcept { p_.dropout_probability = p; }

  // --- observation -------------------------------------------------------------------------
  bool tracking() const noexcept { return tracking_; }
  std::uint32_t frame_number() const noexcept { return frame_; }
  std::uint64_t commands() const noexcept { return commands_; }
  std::uint64_t bad_crc_commands() const noexcept { return bad_crc_; }
  /// The noise-free position [m] (tracker frame) of the newest measurement.
  const double* true_position_m() const noexcept { return truth_m_; }

 private:
  void execute(const char* line, std::size_t len) noexcept;
  void reply_ascii(const char* text) noexcept;
  void reply_bytes(const std::uint8_t* data, std::size_t n) noexcept;
  void measure(std::uint64_t t_ns) noexcept;
  double gaussian() noexcept;
  std::uint64_t next_u64() noexcept;
  void flush() noexcept;

  hal::SerialPort* port_ = nullptr;
  TipSource* tip_ = nullptr;
  TrackerParams p_{};
  std::uint64_t rng_ = 0;
  char line_[hal::ndi::kMaxAsciiBytes + 1] = {};
  std::size_t line_len_ = 0;
  std::uint8_t out_[4096] = {};
  std::size_t out_len_ = 0;
  bool initialised_ = false;
  bool handle_initialised_ = false;
  bool handle_enabled_ = false;
  bool tracking_ = false;
  bool unresponsive_ = false;
  std::uint64_t next_measure_ns_ = 0;
  std::uint32_t frame_ = 0;
  bool have_measurement_ = false;
  bool visible_ = false;
  bool in_volume_ = true;
  double truth_m_[3] = {};
  float measured_mm_[3] = {};
  std::size_t corrupt_offset_ = 0;
  std::uint8_t corrupt_mask_ = 0;
  std::size_t garbage_ = 0;
  std::uint64_t commands_ = 0;
  std::uint64_t bad_crc_ = 0;
};

}  // namespace ogpoe::sim
