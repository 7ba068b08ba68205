// The perturbed "true" robot (see true_robot.hpp).
#include "ogpoe/ctr/true_robot.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace ogpoe::ctr {

TrueRobotParams default_true_robot_params() noexcept {
  return TrueRobotParams{};
}

RobotDesign TrueRobot::perturb(const RobotDesign& nominal, const TrueRobotParams& p) noexcept {
  RobotDesign d = nominal;
  for (int i = 0; i < kTubes; ++i) {
    TubeParams& t = d.tubes[static_cast<std::size_t>(i)];
    t.curvature_per_m *= p.curvature_scale[i];
    t.youngs_modulus_pa *= p.bending_stiffness_scale[i];
    t.shear_modulus_pa *= p.torsional_stiffness_scale[i];
  }
  return d;
}

TrueRobot::TrueRobot(const RobotDesign& nominal, const TrueRobotParams& params,
                     const SolverOptions& options) noexcept
    : params_(params),
      design_(perturb(nominal, params)),
      model_(design_, options),
      static_model_(design_, options) {
  const double angle = params.base_rotation_rad.norm();
  base_r_ =
      angle > 0.0
          ? Mat3(Eigen::AngleAxisd(angle, params.base_rotation_rad / angle).toRotationMatrix())
          : Mat3::Identity();
}

JointVector TrueRobot::apply_offsets(const JointVector& q_cmd) const noexcept {
  JointVector q = q_cmd;
  q.head<3>() += params_.beta_offset_m;
  q.tail<3>() += params_.alpha_offset_rad;
  return q;
}

Status TrueRobot::move_to(const JointVector& q_cmd, TipState& out) noexcept {
  if (!q_cmd.allFinite()) return Status::NonFiniteInput;
  // Play operator: the stage output follows the command only once the command has moved more
  // than half the play away from it, so the delivered angle depends on the direction of motion.
  const Vec3 cmd = q_cmd.tail<3>();
  if (!backlash_initialised_) {
    delivered_alpha_ = cmd;
    backlash_initialised_ = true;
  } else {
    for (int i = 0; i < 3; ++i) {
      const double half = 0.5 * params_.backlash_rad[i];
      if (cmd[i] - delivered_alpha_[i] > half) delivered_alpha_[i] = cmd[i] - half;
      if (cmd[i] - delivered_alpha_[i] < -half) delivered_alpha_[i] = cmd[i] + half;
    }
  }
  JointVector q = q_cmd;
  q.tail<3>() = delivered_alpha_;
  q = apply_offsets(q);
  delivered_ = q;
  // The obstacle is placed in the world frame; the solver works in the robot base frame.
  ContactPlane plane_base = obstacle_;
  plane_base.normal = base_r_.transpose() * obstacle_.normal;
  plane_base.offset_m = obstacle_.offset_m - obstacle_.normal.dot(params_.base_translation_m);
  const Status s = has_obstacle_ ? model_.solve_contact(q, plane_base, out) : model_.solve(q, out);
  if (s != Status::Ok) return s;
  out.position_m = base_r_ * out.position_m + params_.base_translation_m;
  out.rotation = base_r_ * out.rotation;
  out.tip_force_n = base_r_ * out.tip_force_n;
  return Status::Ok;
}

Status TrueRobot::static_tip(const JointVector& q_cmd, Vec3& tip_world_m) noexcept {
  TipState tip;
  const Status s = static_model_.solve(apply_offsets(q_cmd), tip);
  if (s != Status::Ok) return s;
  tip_world_m = base_r_ * tip.position_m + params_.base_translation_m;
  return Status::Ok;
}

Status TrueRobot::static_jacobian(const JointVector& q_cmd,
                                  Eigen::Matrix<double, 3, 6>& jac) noexcept {
  const Status s = static_model_.tip_jacobian(apply_offsets(q_cmd), jac);
  if (s != Status::Ok) return s;
  jac = base_r_ * jac;
  return Status::Ok;
}

}  // namespace ogpoe::ctr
