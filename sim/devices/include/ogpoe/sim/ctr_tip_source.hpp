// Closes the simulated loop: the simulated CiA 402 drives' positions (counts) are converted
// through the master's scaling table into the CTR joint vector and moved onto sim/ctr's
// TrueRobot; its tip becomes the simulated EM tracker's sensor position. Built only when
// sim/ctr is in the tree (target ogpoe::sim_devices_ctr).
#pragma once

#include "ogpoe/ctr/true_robot.hpp"
#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/sim/cia402_drive.hpp"
#include "ogpoe/sim/ndi_tracker.hpp"

namespace ogpoe::sim {

/// TipSource over six simulated drives (nodes of `table`) and a TrueRobot. Each call solves the
/// robot at the drives' current positions (TrueRobot::move_to: backlash, obstacle). Cost: one
/// Cosserat solve per tracker frame (40 Hz). Not RT; the simulation thread only.
class CtrTipSource final : public TipSource {
 public:
  CtrTipSource(SimDriveChain& drives, ctr::TrueRobot& robot,
               const hal::canopen::JointScale* table = hal::canopen::kCtrJointTable) noexcept
      : drives_(drives), robot_(robot), table_(table) {}

  /// Tip [m] in the robot's world frame; false if a drive is missing or the solve failed.
  bool tip_position_m(std::uint64_t t_ns, double position_m[3]) noexcept override;

  /// The joint vector of the last call [m, m, m, rad, rad, rad].
  const ctr::JointVector& last_joints() const noexcept { return q_; }

 private:
  SimDriveChain& drives_;
  ctr::TrueRobot& robot_;
  const hal::canopen::JointScale* table_;
  ctr::JointVector q_ = ctr::JointVector::Zero();
};

}  // namespace ogpoe::sim
