// The RT loop's view of the robot: read the joint state and the tracker, write joint commands.
// This is the runtime's I/O policy; the HAL (hal/: CiA 402 master + NDI tracker client over
// CanBus / SerialPort) is adapted onto it, and simulated plants implement it directly for tests.
// Every call is made from the RT thread: implementations must be non-blocking and allocation-free.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ogpoe::runtime {

inline constexpr int kMaxJoints = 8;
inline constexpr int kMaxOutputs = 8;

/// Joint kinds, for the initialisation motions (translations in metres, rotations in radians).
enum class JointKind : std::uint8_t { Translation, Rotation };

struct JointState {
  double position[kMaxJoints];  ///< [m] for translations, [rad] for rotations
  std::int64_t timestamp_ns;    ///< monotonic time taken at the edge (CAN frame / HAL)
  bool valid;                   ///< false: no fresh joint state this cycle
};

struct TrackerSample {
  double position_m[3];       ///< sensor position in the tracker frame [m]
  std::int64_t timestamp_ns;  ///< monotonic time of the measurement (edge timestamp)
  std::uint32_t frame;        ///< tracker frame number; a new frame number = a new measurement
  bool valid;                 ///< false: no sample ever, missing tool, or out of volume
};

struct JointCommand {
  double position[kMaxJoints];  ///< target positions [m] / [rad]
  /// True while no valid joint state has ever been read: there is no known safe target, so
  /// write() must not move the robot (it services the bus only) and `position` means nothing.
  bool no_target;
};

enum class IoResult : std::uint8_t { Ok, WouldBlock, Error };

class RobotIo {
 public:
  virtual ~RobotIo() = default;
  /// Latest joint state and tracker sample (may be unchanged from the previous call).
  virtual IoResult read(JointState& joints, TrackerSample& tracker) noexcept = 0;
  /// Sends the (already safety-checked) command.
  virtual IoResult write(const JointCommand& command) noexcept = 0;
  /// After a read/write returned Error: the device's own cause in words ("drives: DriveFault
  /// joint 2 ..."), NUL-terminated within `size` bytes; empty if none is known. Called once per
  /// run, on the RT thread, when the I/O fault latches: bounded, allocation-free.
  virtual void describe_fault(char* out, std::size_t size) const noexcept {
    if (size > 0) out[0] = '\0';
  }
};

}  // namespace ogpoe::runtime
