// CANopen master for a chain of CiA 402 drives in cyclic synchronous position (csp) mode:
// NMT, SYNC producer, heartbeat consumer, EMCY consumer, expedited SDO client for the
// configuration, RPDO1 (controlword + target position) / TPDO1 (statusword + actual position),
// and the CiA 402 power state machine with timeouts. Joint positions are in SI units (m for
// tube translations, rad for tube rotations) through a per-joint scaling table.
//
// Real-time split (CANopenNode: "time critical objects such as PDO or SYNC are processed in
// the real-time thread"): everything happens in cycle(), called once per SYNC period by the
// RT loop. cycle() is O(joints + received frames), never allocates and never blocks.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/can_bus.hpp"
#include "ogpoe/hal/canopen/codec.hpp"
#include "ogpoe/hal/clock.hpp"

namespace ogpoe::hal::canopen {

enum class JointUnit : std::uint8_t { Metres, Radians };

/// One row of the scaling table: drive counts <-> joint position in the joint's SI unit.
/// position_unit = (counts - zero_offset_counts) / counts_per_unit.
struct JointScale {
  const char* name = "";  ///< carries the unit, e.g. "tube1_translation_m"
  std::uint8_t node_id = 0;
  JointUnit unit = JointUnit::Metres;
  double counts_per_unit = 1.0;  ///< [counts/m] or [counts/rad]
  std::int32_t zero_offset_counts = 0;
  double min_unit = 0.0;  ///< lower limit [m] or [rad]; also written to 0x607D:01
  double max_unit = 0.0;  ///< upper limit [m] or [rad]; also written to 0x607D:02

  std::int32_t to_counts(double position_unit) const noexcept;
  double to_unit(std::int32_t counts) const noexcept;
};

/// The paper's concentric-tube robot: three tube translations [m] and three rotations [rad], in
/// the joint order of sim/ctr: q = [beta_1, beta_2, beta_3, alpha_1, alpha_2, alpha_3] with
/// beta_i in [-L_i, 0]. Drives (example values; replace with the rig's): 8192 counts/rev
/// encoders (2048-line, x4); translations on a 2 mm/rev lead screw (4.096e6 counts/m),
/// rotations through a 10:1 gearhead (81920 counts/rev). Nodes 1..6.
inline constexpr std::size_t kCtrJoints = 6;
extern const JointScale kCtrJointTable[kCtrJoints];

struct MasterConfig {
  const JointScale* joints = kCtrJointTable;
  std::size_t joint_count = kCtrJoints;       ///< 1..kMaxJoints
  std::uint32_t sync_period_us = 1000;        ///< written to 0x1006; cycle() must run at this rate
  std::uint16_t heartbeat_producer_ms = 100;  ///< written to 0x1017 of every drive
  std::uint32_t heartbeat_timeout_ms = 500;   ///< consumer: fault after this silence
  std::uint32_t sdo_timeout_ms = 100;         ///< per expedited transfer
  std::uint8_t sdo_retries = 2;               ///< re-sends before SdoTimeout
  std::uint32_t state_timeout_ms = 1000;      ///< per CiA 402 transition while enabling
  std::uint32_t pdo_timeout_ms = 200;         ///< no TPDO1 for this long while running: fault
  std::uint32_t following_error_window_counts = 40960;  ///< written to 0x6065
  std::uint8_t max_fault_resets = 2;  ///< fault-reset attempts per joint while enabling
  /// Safe stop when the controller reports error-passive (not only at bus-off).
  bool fault_on_error_passive = true;
};

enum class MasterState : std::uint8_t {
  Idle,         ///< init() done, nothing sent
  Configuring,  ///< NMT pre-operational sent; SDO configuration running
  Starting,     ///< NMT start sent; waiting for heartbeats "operational" and first TPDOs
  Enabling,     ///< power state machine towards Operation Enabled
  Running,      ///< every drive Operation Enabled; targets are followed
  Stopped,      ///< stop() requested: drives disabled (shutdown), NMT stopped
  Faulted,      ///< safe stop (quick stop to every drive), cause in fault()
};
const char* to_string(MasterState s) noexcept;

enum class FaultCause : std::uint8_t {
  None,
  BusOff,            ///< the local controller went bus-off (CanBusStatus in fault())
  BusError,          ///< send() returned Error
  HeartbeatTimeout,  ///< a drive stopped producing heartbeats
  NodeReset,         ///< a drive's heartbeat left "operational" (boot-up, stopped)
  PdoTimeout,        ///< no TPDO1 from a running drive
  DriveFault,        ///< statusword reports Fault / fault reaction (EMCY code in fault())
  SdoAbort,          ///< a drive refused a configuration write (abort code in fault())
  SdoTimeout,        ///< a drive did not answer a configuration transfer
  StateTimeout,      ///< a power-state transition did not happen in time
  ConfigMismatch,    ///< modes of operation display != csp after configuration
  BusErrorPassive,   ///< the local controller went error-passive (fault_on_error_passive)
};
const char* to_string(FaultCause c) noexcept;

/// The latched cause of the last safe stop.
struct MasterFault {
  FaultCause cause = FaultCause::None;
  std::size_t joint = 0;        ///< index into the scaling table (when per joint)
  std::uint16_t emcy_code = 0;  ///< latest EMCY of that joint (0: none)
  std::uint32_t sdo_abort_code = 0;
  CanBusStatus bus{};  ///< bus status at the time
  std::uint64_t timestamp_ns = 0;
};

struct JointStatus {
  NmtState nmt = NmtState::Unknown;
  Cia402State state = Cia402State::Unknown;
  std::uint16_t statusword = 0;
  std::int32_t actual_counts = 0;
  double actual_unit = 0.0;  ///< [m] or [rad]
  std::int32_t target_counts = 0;
  std::uint64_t last_tpdo_ns = 0;
  std::uint64_t last_heartbeat_ns = 0;
  std::uint16_t last_emcy_code = 0;
  std::uint8_t error_register = 0;
  std::uint32_t emcy_count = 0;
  std::uint8_t fault_resets = 0;
  bool configured = false;
  bool target_clamped = false;  ///< the last set_target() was outside the limits
};

/// Monotonic counters of the master.
struct MasterCounters {
  std::uint64_t cycles = 0;
  std::uint64_t syncs_sent = 0;
  std::uint64_t rpdos_sent = 0;
  std::uint64_t tpdos_received = 0;
  std::uint64_t heartbeats_received = 0;
  std::uint64_t emcy_received = 0;
  std::uint64_t sdo_transfers = 0;
  std::uint64_t sdo_retries = 0;
  std::uint64_t tx_would_block = 0;  ///< frames not sent this cycle (retried or superseded)
  std::uint64_t invalid_frames = 0;  ///< malformed frames (wrong length, unknown NMT state...)
  std::uint64_t ignored_frames = 0;  ///< well-formed frames of other nodes / other objects
  std::uint64_t faults = 0;
};

class Cia402Master {
 public:
  static constexpr std::size_t kMaxJoints = 8;
  static constexpr std::size_t kMaxSdoSteps = 20;  ///< configuration transfers per drive

  /// Binds the bus and the clock (both must outlive the master) and validates the config
  /// (joint count, distinct node ids 1..127, finite scales). Returns false on a bad config.
  /// Context: init-only. Allocates: never.
  bool init(CanBus& bus, const Clock& clock, const MasterConfig& config) noexcept;

  /// Starts (or restarts after stop()/fault) the bring-up: NMT pre-operational, SDO
  /// configuration, NMT start, enable. Progress happens in cycle().
  void start() noexcept;
  /// Orderly stop: controlword shutdown to every drive, then NMT stop.
  void stop() noexcept;
  /// Clears a latched fault and restarts the bring-up (drives in Fault get a fault reset).
  void fault_reset() noexcept { start(); }

  /// Sets a joint's target [m or rad]. Clamped to [min_unit, max_unit]; returns false (and
  /// sets target_clamped) if it had to clamp or the joint index is out of range. RT-safe.
  bool set_target(std::size_t joint, double position_unit) noexcept;

  /// One SYNC period: drain received frames, supervise (bus-off, heartbeat, PDO, statusword),
  /// advance the bring-up, send RPDO1 of every drive and then SYNC. RT-safe.
  void cycle() noexcept;

  MasterState state() const noexcept { return state_; }
  bool running() const noexcept { return state_ == MasterState::Running; }
  const MasterFault& fault() const noexcept { return fault_; }
  const JointStatus& joint(std::size_t i) const noexcept { return joints_[i < kMaxJoints ? i : 0]; }
  std::size_t joint_count() const noexcept { return config_.joint_count; }
  const JointScale& scale(std::size_t i) const noexcept { return config_.joints[i]; }
  const MasterCounters& counters() const noexcept { return counters_; }

 private:
  struct SdoStep {
    bool upload = false;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    std::uint8_t size = 0;
    std::uint32_t value = 0;  // download value / expected upload value
  };
  struct SdoChannel {
    std::size_t step = 0;
    bool waiting = false;
    std::uint8_t tries = 0;
    std::uint64_t sent_ns = 0;
  };

  void build_sdo_plan(std::size_t j) noexcept;
  void handle(const CanFrame& f) noexcept;
  void run_sdo(std::size_t j, std::uint64_t now_ns) noexcept;
  void enter_fault(FaultCause cause, std::size_t joint, std::uint64_t now_ns) noexcept;
  bool send(const CanFrame& f) noexcept;
  std::size_t joint_of(std::uint8_t node_id) const noexcept;
  static std::uint64_t ms_to_ns(std::uint32_t ms) noexcept {
    return static_cast<std::uint64_t>(ms) * 1000000ULL;
  }

  CanBus* bus_ = nullptr;
  const Clock* clock_ = nullptr;
  MasterConfig config_{};
  MasterState state_ = MasterState::Idle;
  MasterFault fault_{};
  MasterCounters counters_{};
  JointStatus joints_[kMaxJoints]{};
  SdoStep plan_[kMaxJoints][kMaxSdoSteps]{};
  std::size_t plan_len_[kMaxJoints]{};
  SdoChannel sdo_[kMaxJoints]{};
  std::uint64_t state_entered_ns_[kMaxJoints]{};
  Cia402State last_state_[kMaxJoints]{};
  std::uint16_t last_cw_[kMaxJoints]{};
  std::uint64_t reset_sent_ns_[kMaxJoints]{};      // clock_ time of the last fault reset
  std::uint64_t tpdo_seen_ns_[kMaxJoints]{};       // clock_ time of the last TPDO1
  std::uint64_t heartbeat_seen_ns_[kMaxJoints]{};  // clock_ time of the last heartbeat
  std::uint64_t phase_started_ns_ = 0;
};

}  // namespace ogpoe::hal::canopen
