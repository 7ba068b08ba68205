// The "true" robot: the same Cosserat mechanics as the analytical model plus what that model
// ignores, so that the analytical model's free-space tip error is what Lederer et al. measured on
// hardware (4.8 +- 1.5 mm). Effects (all documented in docs/ctr.md):
//  - inter-tube clearance straightens the assembly: effective precurvature and stiffness factors
//    per tube (the explanation given for the paper's model error);
//  - calibration offsets: joint zero offsets and a base (registration) transform;
//  - torsional friction in the rotation stages: a play operator (backlash) per rotation, so the
//    delivered angle lags the command by half the play in the direction of motion;
//  - an optional obstacle: a stiff plane met by the tip, with the loaded equilibrium computed by
//    the same solver with a tip-force boundary condition (penalty contact).
#pragma once

#include "ogpoe/ctr/cosserat.hpp"

namespace ogpoe::ctr {

struct TrueRobotParams {
  // Values chosen (tools/ctr_report.cpp measures them) so that the nominal model's tip error
  // along the 600-point workspace trajectory is 4.8 +- 1.5 mm, the paper's free-space figure.
  Vec3 curvature_scale{0.97, 0.975, 0.98};           ///< kappa_true / kappa_nominal (clearance)
  Vec3 bending_stiffness_scale{0.88, 1.0, 1.136};    ///< E_true / E_nominal (clearance, alloy)
  Vec3 torsional_stiffness_scale{0.85, 0.85, 0.85};  ///< G_true / G_nominal
  Vec3 beta_offset_m{0.4e-3, -0.3e-3, 0.25e-3};      ///< delivered beta = command + offset
  Vec3 alpha_offset_rad{0.030, -0.021, 0.015};       ///< delivered alpha = command + offset
  Vec3 backlash_rad{0.035, 0.035, 0.035};            ///< full play width of each rotation stage
  Vec3 base_rotation_rad{0.0119, -0.0139, 0.0080};   ///< registration error (axis-angle, 1.1 deg)
  Vec3 base_translation_m{1.76e-3, -1.26e-3, 1.26e-3};  ///< registration error (2.5 mm)
};

/// The nominal perturbations used by the experiments (the defaults above).
TrueRobotParams default_true_robot_params() noexcept;

class TrueRobot {
 public:
  TrueRobot(const RobotDesign& nominal, const TrueRobotParams& params,
            const SolverOptions& options = {}) noexcept;

  /// Commands q; updates the backlash state, solves the (possibly loaded) equilibrium and returns
  /// the tip in the tracker/world frame (base transform applied).
  Status move_to(const JointVector& q_cmd, TipState& out) noexcept;

  /// Tip for command q with the rotation stages centred in their play (no history, no obstacle);
  /// the static map used for inverse kinematics.
  Status static_tip(const JointVector& q_cmd, Vec3& tip_world_m) noexcept;
  /// d(static tip)/d(command) in the world frame.
  Status static_jacobian(const JointVector& q_cmd, Eigen::Matrix<double, 3, 6>& jac) noexcept;

  void set_obstacle(const ContactPlane& plane) noexcept {
    obstacle_ = plane;
    has_obstacle_ = true;
  }
  void clear_obstacle() noexcept { has_obstacle_ = false; }
  bool has_obstacle() const noexcept { return has_obstacle_; }
  /// Forget the rotation history (stages centred on the next command).
  void reset() noexcept {
    backlash_initialised_ = false;
    model_.reset_guess();
  }

  /// Joint values the tubes actually receive for the last command (offsets and play applied).
  const JointVector& delivered_joints() const noexcept { return delivered_; }
  const RobotDesign& true_design() const noexcept { return design_; }
  const TrueRobotParams& params() const noexcept { return params_; }
  /// Base (registration) transform: world = R p + t.
  const Mat3& base_rotation() const noexcept { return base_r_; }
  const Vec3& base_translation() const noexcept { return params_.base_translation_m; }

 private:
  static RobotDesign perturb(const RobotDesign& nominal, const TrueRobotParams& p) noexcept;
  JointVector apply_offsets(const JointVector& q_cmd) const noexcept;

  TrueRobotParams params_;
  RobotDesign design_;
  CosseratModel model_;
  CosseratModel static_model_;  ///< separate warm start for IK queries
  Mat3 base_r_;
  ContactPlane obstacle_{};
  bool has_obstacle_ = false;
  bool backlash_initialised_ = false;
  Vec3 delivered_alpha_ = Vec3::Zero();
  JointVector delivered_ = JointVector::Zero();
};

}  // namespace ogpoe::ctr
