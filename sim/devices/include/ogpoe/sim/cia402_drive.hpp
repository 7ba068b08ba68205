// Simulated CiA 402 servo drives (CANopen slaves) speaking the same protocol as real ones over
// any hal::CanBus: NMT slave with boot-up and heartbeat producer, expedited SDO server over a
// small object dictionary, synchronous RPDO1/TPDO1 in cyclic synchronous position mode, the
// power state machine, software position limits, position following with a first-order lag
// and a velocity limit, following-error supervision, and injectable faults (EMCY).
// In host simulation they sit on a hal::SimCanNetwork port; in HIL on a SocketCAN vcan0 socket.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/can_bus.hpp"
#include "ogpoe/hal/canopen/codec.hpp"

namespace ogpoe::sim {

struct DriveParams {
  std::uint8_t node_id = 1;
  /// Time constant of the position loop [s]: pos += (target - pos) * (1 - exp(-T/tau)) per
  /// SYNC period T (0x1006). A servo with ~25 Hz bandwidth has tau ~ 6 ms.
  double lag_tau_s = 0.006;
  double max_velocity_counts_per_s = 2.0e6;  ///< slew limit of the simulated axis
  std::int32_t initial_position_counts = 0;
  /// Hardware travel limits [counts] (end stops); software limits come from 0x607D.
  std::int32_t hard_min_counts = -2000000000;
  std::int32_t hard_max_counts = 2000000000;
};

/// One drive. Call on_frame() for every frame on the bus and tick() regularly (>= 1 kHz is not
/// required: heartbeats are produced from time stamps). Allocates: never.
class SimCia402Drive {
 public:
  void configure(const DriveParams& p) noexcept;
  /// Power-on: NMT boot-up (sends the boot-up heartbeat on the next tick), OD defaults.
  void power_on() noexcept;

  /// Handles one received frame; replies (SDO, TPDO, EMCY) go out on `bus`.
  void on_frame(const hal::CanFrame& f, std::uint64_t now_ns, hal::CanBus& bus) noexcept;
  /// Time-driven duties: boot-up message, heartbeat producer.
  void tick(std::uint64_t now_ns, hal::CanBus& bus) noexcept;

  // --- fault injection -----------------------------------------------------------------
  /// Enters fault reaction, then Fault, and sends EMCY `code` (e.g. 0x2310 overcurrent).
  /// `persistent`: fault reset does not clear it until clear_fault_condition().
  void inject_fault(std::uint16_t emcy_code, bool persistent = false) noexcept;
  void clear_fault_condition() noexcept { fault_persistent_ = false; }
  /// A dead node: no heartbeat, no PDO, no SDO reply while true.
  void set_silent(bool silent) noexcept { silent_ = silent; }
  /// Refuses SDO writes to `index` with `abort_code` (e.g. an unsupported mode).
  void refuse_sdo(std::uint16_t index, std::uint32_t abort_code) noexcept {
    refuse_index_ = index;
    refuse_code_ = abort_code;
  }

  // --- observation ---------------------------------------------------------------------
  std::uint8_t node_id() const noexcept { return p_.node_id; }
  hal::canopen::NmtState nmt() const noexcept { return nmt_; }
  hal::canopen::Cia402State state() const noexcept { return state_; }
  std::uint16_t statusword() const noexcept;
  std::int32_t position_counts() const noexcept;
  std::int32_t target_counts() const noexcept { return target_counts_; }
  std::int8_t mode() const noexcept { return mode_; }
  std::uint32_t sdo_writes() const noexcept { return sdo_writes_; }
  std::uint32_t syncs() const noexcept { return syncs_; }

 private:
  void on_sdo(const hal::canopen::Message& m, hal::CanBus& bus) noexcept;
  std::uint32_t sdo_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                          std::uint8_t size) noexcept;  // returns abort code or 0
  std::uint32_t sdo_read(std::uint16_t index, std::uint8_t sub, std::uint32_t& value,
                         std::uint8_t& size) const noexcept;
  void apply_controlword(std::uint16_t cw) noexcept;
  void on_sync(std::uint64_t now_ns, hal::CanBus& bus) noexcept;
  void enter_fault(std::uint16_t code, hal::CanBus* bus) noexcept;
  bool rpdo_valid() const noexcept;
  bool tpdo_valid() const noexcept;
  void emit(hal::CanBus& bus, const hal::CanFrame& f) noexcept;

  DriveParams p_{};
  hal::canopen::NmtState nmt_ = hal::canopen::NmtState::BootUp;
  hal::canopen::Cia402State state_ = hal::canopen::Cia402State::NotReadyToSwitchOn;
  bool boot_pending_ = false;
  std::uint64_t last_heartbeat_ns_ = 0;
  // object dictionary
  std::uint16_t heartbeat_ms_ = 0;
  std::uint32_t cycle_period_us_ = 0;
  std::uint8_t rpdo_type_ = 255;
  std::uint8_t tpdo_type_ = 255;
  std::uint8_t rpdo_count_ = 2;
  std::uint8_t tpdo_count_ = 2;
  std::uint32_t rpdo_map_[2] = {};
  std::uint32_t tpdo_map_[2] = {};
  std::int32_t sw_min_counts_ = 0;
  std::int32_t sw_max_counts_ = 0;
  std::uint32_t following_window_counts_ = 0xFFFFFFFFU;
  std::int8_t mode_ = 0;
  std::uint16_t error_code_ = 0;
  std::uint16_t controlword_ = 0;
  std::uint16_t latched_cw_ = 0;
  std::int32_t latched_target_ = 0;
  bool rpdo_pending_ = false;
  // motion
  double position_counts_ = 0.0;
  std::int32_t target_counts_ = 0;
  bool limit_active_ = false;
  bool following_error_ = false;
  std::uint64_t last_sync_ns_ = 0;
  // faults
  bool fault_persistent_ = false;
  bool fault_reaction_ = false;
  std::uint16_t pending_emcy_ = 0;
  bool emcy_pending_ = false;
  bool silent_ = false;
  std::uint16_t refuse_index_ = 0;
  std::uint32_t refuse_code_ = 0;
  std::uint32_t sdo_writes_ = 0;
  std::uint32_t syncs_ = 0;
};

/// Up to kMax drives sharing one bus endpoint (one SimCanPort, or one SocketCAN socket in HIL):
/// poll() drains the bus, dispatches every frame to every drive, then runs their tick().
class SimDriveChain {
 public:
  static constexpr std::size_t kMax = 8;

  /// Adds a drive (power_on() is called). Returns nullptr when full.
  SimCia402Drive* add(const DriveParams& p) noexcept;
  /// The CTR's six drives, nodes 1..6, starting at the given counts (nullptr: all zero).
  void add_ctr_drives(const std::int32_t* initial_counts = nullptr) noexcept;
  /// One simulation step. O(frames x drives). Returns frames processed.
  std::size_t poll(hal::CanBus& bus, std::uint64_t now_ns) noexcept;

  std::size_t size() const noexcept { return count_; }
  SimCia402Drive& drive(std::size_t i) noexcept { return drives_[i < kMax ? i : 0]; }
  /// The drive with this node id, or nullptr.
  SimCia402Drive* by_node(std::uint8_t node_id) noexcept;

 private:
  SimCia402Drive drives_[kMax]{};
  std::size_t count_ = 0;
};

}  // namespace ogpoe::sim
