// Decoding of SocketCAN error frames (linux/can/error.h layout) into CanBusStatus and counters.
// Pure and portable (no Linux headers), so the host tests and the fuzzer exercise it even
// where the kernel has no CAN.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/can_bus.hpp"

namespace ogpoe::hal {

/// Error-frame layout constants, identical to linux/can/error.h (and CAN_ERR_FLAG).
namespace linux_can_err {
inline constexpr std::uint32_t kFlag = 0x20000000U;  ///< CAN_ERR_FLAG in can_id
inline constexpr std::uint32_t kMask = 0x1FFFFFFFU;  ///< CAN_ERR_MASK
inline constexpr std::uint32_t kTxTimeout = 0x001U;
inline constexpr std::uint32_t kLostArb = 0x002U;
inline constexpr std::uint32_t kCrtl = 0x004U;
inline constexpr std::uint32_t kProt = 0x008U;
inline constexpr std::uint32_t kTrx = 0x010U;
inline constexpr std::uint32_t kAck = 0x020U;
inline constexpr std::uint32_t kBusOff = 0x040U;
inline constexpr std::uint32_t kBusError = 0x080U;
inline constexpr std::uint32_t kRestarted = 0x100U;
inline constexpr std::uint32_t kCnt = 0x200U;  ///< TEC/REC valid in data[6]/data[7] (5.16+)
// data[1] (controller problems)
inline constexpr std::uint8_t kCrtlRxOverflow = 0x01;
inline constexpr std::uint8_t kCrtlTxOverflow = 0x02;
inline constexpr std::uint8_t kCrtlRxWarning = 0x04;
inline constexpr std::uint8_t kCrtlTxWarning = 0x08;
inline constexpr std::uint8_t kCrtlRxPassive = 0x10;
inline constexpr std::uint8_t kCrtlTxPassive = 0x20;
inline constexpr std::uint8_t kCrtlActive = 0x40;
}  // namespace linux_can_err

/// Applies one error frame (can_id with kFlag set, 8 data bytes) to `status` and `counters`.
/// State transitions are counted once per entry (bus_off, error_passive, error_warning).
/// `len` < 8 is tolerated: missing bytes read as zero. Cost O(1). Allocates: never.
/// Returns false (and changes nothing) if can_id is not an error frame.
bool decode_can_error_frame(std::uint32_t can_id, const std::uint8_t* data, std::size_t len,
                            std::uint64_t timestamp_ns, CanBusStatus& status,
                            CanCounters& counters) noexcept;

}  // namespace ogpoe::hal
