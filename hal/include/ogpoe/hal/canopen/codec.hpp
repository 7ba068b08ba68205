// CANopen (CiA 301) frame encoding and decoding for the predefined connection set, and the
// CiA 402 (IEC 61800-7-201) statusword/controlword vocabulary. Pure functions on CanFrame:
// no state, no allocation, no OS — shared by the master (hal/canopen), the simulated drives
// (sim/devices), the candump log checker and the fuzzer.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/can_bus.hpp"

namespace ogpoe::hal::canopen {

// --- Predefined connection set (CiA 301 §7.3.5): COB-ID = function code + node id ---------
inline constexpr std::uint32_t kCobNmt = 0x000;
inline constexpr std::uint32_t kCobSync = 0x080;
inline constexpr std::uint32_t kCobEmcyBase = 0x080;   // + node (1..127)
inline constexpr std::uint32_t kCobTpdo1Base = 0x180;  // drive -> master
inline constexpr std::uint32_t kCobRpdo1Base = 0x200;  // master -> drive
inline constexpr std::uint32_t kCobSdoTxBase = 0x580;  // server (drive) -> client (master)
inline constexpr std::uint32_t kCobSdoRxBase = 0x600;  // client -> server
inline constexpr std::uint32_t kCobHeartbeatBase = 0x700;
inline constexpr std::uint8_t kMaxNodeId = 127;

enum class NmtCommand : std::uint8_t {
  Start = 0x01,
  Stop = 0x02,
  EnterPreOperational = 0x80,
  ResetNode = 0x81,
  ResetCommunication = 0x82,
};

/// NMT state as carried in heartbeat byte 0 (CiA 301 §7.2.8.3.2.3).
enum class NmtState : std::uint8_t {
  BootUp = 0x00,
  Stopped = 0x04,
  Operational = 0x05,
  PreOperational = 0x7F,
  Unknown = 0xFF,  ///< no heartbeat seen yet (not on the wire)
};

const char* to_string(NmtState s) noexcept;

// --- Object dictionary indices used by the CiA 402 master ----------------------------------
inline constexpr std::uint16_t kOdErrorRegister = 0x1001;
inline constexpr std::uint16_t kOdCommCyclePeriod = 0x1006;    // u32 [us]
inline constexpr std::uint16_t kOdHeartbeatProducer = 0x1017;  // u16 [ms]
inline constexpr std::uint16_t kOdRpdo1Comm = 0x1400;
inline constexpr std::uint16_t kOdRpdo1Map = 0x1600;
inline constexpr std::uint16_t kOdTpdo1Comm = 0x1800;
inline constexpr std::uint16_t kOdTpdo1Map = 0x1A00;
inline constexpr std::uint16_t kOdErrorCode = 0x603F;
inline constexpr std::uint16_t kOdControlword = 0x6040;
inline constexpr std::uint16_t kOdStatusword = 0x6041;
inline constexpr std::uint16_t kOdModesOfOperation = 0x6060;
inline constexpr std::uint16_t kOdModesDisplay = 0x6061;
inline constexpr std::uint16_t kOdPositionActual = 0x6064;
inline constexpr std::uint16_t kOdFollowingErrorWindow = 0x6065;  // u32 [counts]
inline constexpr std::uint16_t kOdTargetPosition = 0x607A;
inline constexpr std::uint16_t kOdSoftwareLimit = 0x607D;  // sub 1 min, sub 2 max [counts]
inline constexpr std::int8_t kModeCyclicSyncPosition = 8;  // 0x6060 value "csp"

/// PDO mapping entry (index << 16 | sub << 8 | bit length), CiA 301 §7.4.8.
constexpr std::uint32_t pdo_map_entry(std::uint16_t index, std::uint8_t sub,
                                      std::uint8_t bits) noexcept {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}

// --- CiA 402 power state machine (IEC 61800-7-201 §5.4, statusword bit patterns) -----------
enum class Cia402State : std::uint8_t {
  NotReadyToSwitchOn,
  SwitchOnDisabled,
  ReadyToSwitchOn,
  SwitchedOn,
  OperationEnabled,
  QuickStopActive,
  FaultReactionActive,
  Fault,
  Unknown,
};

const char* to_string(Cia402State s) noexcept;

/// Decodes statusword bits 0,1,2,3,5,6 (masks 0x4F / 0x6F of the standard table).
constexpr Cia402State decode_statusword(std::uint16_t sw) noexcept {
  if ((sw & 0x4F) == 0x00) return Cia402State::NotReadyToSwitchOn;
  if ((sw & 0x4F) == 0x40) return Cia402State::SwitchOnDisabled;
  if ((sw & 0x6F) == 0x21) return Cia402State::ReadyToSwitchOn;
  if ((sw & 0x6F) == 0x23) return Cia402State::SwitchedOn;
  if ((sw & 0x6F) == 0x27) return Cia402State::OperationEnabled;
  if ((sw & 0x6F) == 0x07) return Cia402State::QuickStopActive;
  if ((sw & 0x4F) == 0x0F) return Cia402State::FaultReactionActive;
  if ((sw & 0x4F) == 0x08) return Cia402State::Fault;
  return Cia402State::Unknown;
}

/// Statusword bits beyond the state pattern.
namespace sw {
inline constexpr std::uint16_t kVoltageEnabled = 1U << 4;
inline constexpr std::uint16_t kWarning = 1U << 7;
inline constexpr std::uint16_t kRemote = 1U << 9;
inline constexpr std::uint16_t kTargetReached = 1U << 10;
inline constexpr std::uint16_t kInternalLimit = 1U << 11;
inline constexpr std::uint16_t kTargetFollowed = 1U << 12;  ///< csp: drive follows the target
inline constexpr std::uint16_t kFollowingError = 1U << 13;  ///< csp
}  // namespace sw

/// Controlword commands (IEC 61800-7-201 Table 4); fault reset acts on the 0->1 edge of bit 7.
namespace cw {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kDisableOperation = 0x0007;
inline constexpr std::uint16_t kFaultReset = 0x0080;
}  // namespace cw

/// The controlword that moves a drive from `s` one step towards Operation Enabled
/// (shutdown -> switch on -> enable operation; fault -> fault reset).
std::uint16_t controlword_towards_enabled(Cia402State s) noexcept;

// --- SDO (expedited transfers only, CiA 301 §7.2.4.3) ---------------------------------------
namespace sdo {
inline constexpr std::uint32_t kAbortTimeout = 0x05040000;
inline constexpr std::uint32_t kAbortCommandInvalid = 0x05040001;
inline constexpr std::uint32_t kAbortUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kAbortReadOnly = 0x06010002;
inline constexpr std::uint32_t kAbortNoObject = 0x06020000;
inline constexpr std::uint32_t kAbortLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kAbortNoSubindex = 0x06090011;
inline constexpr std::uint32_t kAbortValueRange = 0x06090030;
inline constexpr std::uint32_t kAbortGeneral = 0x08000000;
}  // namespace sdo

// --- Encoders (always produce well-formed frames) -------------------------------------------
CanFrame make_nmt(NmtCommand cmd, std::uint8_t node_id) noexcept;  ///< node 0: all nodes
CanFrame make_sync() noexcept;
CanFrame make_heartbeat(std::uint8_t node_id, NmtState state) noexcept;
/// EMCY: error code (CiA 301 Table 21 / CiA 402 codes), error register, 5 vendor bytes.
CanFrame make_emcy(std::uint8_t node_id, std::uint16_t error_code, std::uint8_t error_register,
                   const std::uint8_t* vendor = nullptr) noexcept;
/// Expedited download request (client -> server) of 1..4 bytes, little endian.
CanFrame make_sdo_download(std::uint8_t node_id, std::uint16_t index, std::uint8_t sub,
                           std::uint32_t value, std::uint8_t size_bytes) noexcept;
CanFrame make_sdo_upload_request(std::uint8_t node_id, std::uint16_t index,
                                 std::uint8_t sub) noexcept;
/// Server replies.
CanFrame make_sdo_download_ack(std::uint8_t node_id, std::uint16_t index,
                               std::uint8_t sub) noexcept;
CanFrame make_sdo_upload_reply(std::uint8_t node_id, std::uint16_t index, std::uint8_t sub,
                               std::uint32_t value, std::uint8_t size_bytes) noexcept;
/// Abort, either direction: `from_server` picks the COB-ID (0x580 vs 0x600 + node).
CanFrame make_sdo_abort(std::uint8_t node_id, std::uint16_t index, std::uint8_t sub,
                        std::uint32_t abort_code, bool from_server) noexcept;
/// RPDO1 (default CiA 402 csp mapping): controlword u16 + target position i32 = 6 bytes.
CanFrame make_rpdo1(std::uint8_t node_id, std::uint16_t controlword,
                    std::int32_t target_position_counts) noexcept;
/// TPDO1: statusword u16 + position actual value i32 = 6 bytes.
CanFrame make_tpdo1(std::uint8_t node_id, std::uint16_t statusword,
                    std::int32_t position_actual_counts) noexcept;

// --- Decoder ---------------------------------------------------------------------------------
enum class MessageKind : std::uint8_t {
  Invalid,  ///< malformed: wrong length, extended id, RTR, bad command/node (see `error`)
  Nmt,
  Sync,
  Emcy,
  Tpdo1,
  Rpdo1,
  SdoRequest,  ///< client -> server (0x600 + node)
  SdoReply,    ///< server -> client (0x580 + node)
  Heartbeat,
  Other,  ///< well-formed but outside the predefined set this master uses (e.g. PDO2..4)
};

const char* to_string(MessageKind k) noexcept;

/// SDO command specifier classes after decoding byte 0.
enum class SdoCommand : std::uint8_t {
  None,
  DownloadRequest,  ///< expedited, `size` 1..4 (0 = size not indicated)
  DownloadAck,
  UploadRequest,
  UploadReply,  ///< expedited, `size` 1..4 (0 = not indicated)
  Abort,
  Segmented,  ///< non-expedited / segmented / block: not supported by this stack
};

/// One decoded frame. Only the fields of `kind` are meaningful.
struct Message {
  MessageKind kind = MessageKind::Invalid;
  std::uint8_t node_id = 0;  ///< sender (Emcy/Tpdo/SdoReply/Heartbeat) or addressee
  // NMT
  NmtCommand nmt_command = NmtCommand::Start;
  // Heartbeat
  NmtState nmt_state = NmtState::Unknown;
  // EMCY
  std::uint16_t emcy_code = 0;
  std::uint8_t error_register = 0;
  // PDO1 (both directions): word = statusword (TPDO) or controlword (RPDO)
  std::uint16_t word = 0;
  std::int32_t position_counts = 0;
  // SDO
  SdoCommand sdo = SdoCommand::None;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t size = 0;
  std::uint32_t value = 0;  ///< data (expedited) or abort code
  // SYNC: optional counter (CiA 301 §7.2.5), 0 when absent
  std::uint8_t sync_counter = 0;
  /// Why a frame is Invalid (a static string).
  const char* error = nullptr;
};

/// Decodes any frame against the predefined connection set with the default PDO mapping.
/// Total: every input yields a Message (Invalid with a reason, never UB). O(1), never allocates.
Message decode(const CanFrame& frame) noexcept;

/// Human-readable CiA 301/402 text for common EMCY codes ("overcurrent", "following error").
const char* emcy_text(std::uint16_t code) noexcept;

}  // namespace ogpoe::hal::canopen
