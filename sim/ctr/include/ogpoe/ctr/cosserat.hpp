// Geometrically exact, torsionally compliant Cosserat-rod kinematics of a three-tube
// concentric-tube robot (Rucker, Jones & Webster 2010; Dupont et al. 2010), solved by shooting.
//
// Free space: Newton on the three base torsions u_iz(0) so that u_iz = 0 at every tube tip.
// Tip force F (a point load, e.g. from contact): Newton on u_iz(0) and the base bending moment so
// that additionally the distal bending moment vanishes (the full Rucker model with m and n = F).
// Contact with a stiff plane: the force magnitude is one more unknown, fixed by a penalty law
// f = k_c * penetration (frictionless, along the plane normal).
//
// Jacobians are exact derivatives of the discrete RK4 map, obtained by evaluating the same
// templated integrator on dual numbers (see detail/shooting.hpp). Everything is fixed-size: no
// heap, no exceptions; the cost of a solve is bounded by max_iterations shots of fixed length.
#pragma once

#include <Eigen/Core>

#include "ogpoe/ctr/design.hpp"
#include "ogpoe/ctr/detail/shooting.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe::ctr {

struct SolverOptions {
  int steps_per_segment = 8;          ///< RK4 steps on each of the 6 segments (fixed: bounded WCET)
  int max_iterations = 20;            ///< Newton iterations per attempt (a cold restart may follow)
  double tolerance = 1e-10;           ///< max-norm of the boundary residuals (1/m; m for contact)
  double continuation_step_m = 1e-3;  ///< path-following sub-step in translation
  double continuation_step_rad = 0.05;  ///< path-following sub-step in rotation (~3 deg)
  int max_substeps = 32;                ///< path-following sub-steps per solve (<= kMaxSubsteps)
  /// After a failed path-following attempt, retry from the aligned (zero-torsion) configuration
  /// and then with plain Newton. Off: a solve costs at most max_substeps x max_iterations Newton
  /// iterations (one dual-number shot each, plus line-search shots) and then reports failure.
  bool allow_cold_restart = true;
  static constexpr int kMaxStepsPerSegment = 64;
  static constexpr int kMaxSubsteps = 32;  ///< bound on path-following sub-steps per solve
};

/// A stiff obstacle: the half-space normal . p < offset is solid. Contact is frictionless and
/// modelled by a penalty spring of stiffness `stiffness_n_per_m` acting on the tip only.
struct ContactPlane {
  Vec3 normal = Vec3::UnitZ();  ///< unit normal pointing out of the obstacle
  double offset_m = 0.0;        ///< plane: normal . p = offset
  double stiffness_n_per_m = 5000.0;
  /// Penetration depth of a point (positive inside the obstacle).
  double penetration_m(const Vec3& p) const noexcept { return offset_m - normal.dot(p); }
};

/// Result of a solve, in the robot base frame (z along the insertion axis, origin at s = 0).
struct TipState {
  Vec3 position_m = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();  ///< backbone (Bishop) frame at the distal end
  Vec3 tip_force_n = Vec3::Zero();   ///< external point force applied at the tip
  Vec3 base_torsion_per_m = Vec3::Zero();
  Eigen::Vector2d base_moment_nm = Eigen::Vector2d::Zero();
  double residual = 0.0;  ///< max-norm of the boundary residuals at the returned solution
  int iterations = 0;     ///< Newton iterations used (all attempts)
  bool in_contact = false;
};

/// Backbone points of one solve (s = 0 first, then one per RK4 step).
struct Backbone {
  static constexpr int kCapacity = 6 * SolverOptions::kMaxStepsPerSegment + 1;
  Vec3 points_m[kCapacity];
  int count = 0;
};

class CosseratModel {
 public:
  explicit CosseratModel(const RobotDesign& design, const SolverOptions& options = {}) noexcept;

  /// Free-space equilibrium. The solution is continued from this object's previous solution along
  /// the straight joint-space segment (sub-steps of continuation_step_*, at most kMaxSubsteps), so
  /// consecutive calls follow one equilibrium branch like the physical robot. Without a previous
  /// solution (or if following fails) it starts from the tubes aligned at alpha_3 (zero torsion)
  /// and opens the relative rotations. Cost: at most 2 x kMaxSubsteps x max_iterations shots.
  Status solve(const JointVector& q, TipState& out) noexcept;
  /// Equilibrium under a known point force at the tip (base frame, N).
  Status solve_loaded(const JointVector& q, const Vec3& tip_force_n, TipState& out) noexcept;
  /// Equilibrium against a stiff plane: free space if the free tip is outside the obstacle,
  /// otherwise the penalty-contact equilibrium (force along the normal, magnitude solved for).
  Status solve_contact(const JointVector& q, const ContactPlane& plane, TipState& out) noexcept;

  /// d(tip position)/dq in free space at q (implicit-function theorem on the converged
  /// shooting problem; exact for the discrete model). Solves at q first.
  Status tip_jacobian(const JointVector& q, Eigen::Matrix<double, 3, 6>& jac) noexcept;

  /// Free-space torsion residual r(u_z(0)) and its exact Jacobian dr/du_z(0) (for tests).
  void torsion_residual(const JointVector& q, const Vec3& uz0, Vec3& r,
                        Eigen::Matrix3d& dr_duz0) const noexcept;
  /// Loaded residual: unknowns [u_z(0), m_xy(0)] (5), residual [u_z tips, (R^T m)_xy / k_1b].
  void loaded_residual(const JointVector& q, const Vec3& tip_force_n,
                       const Eigen::Matrix<double, 5, 1>& y, Eigen::Matrix<double, 5, 1>& r,
                       Eigen::Matrix<double, 5, 5>& jac) const noexcept;

  /// Backbone of the free-space solution at the current warm start (call after solve()).
  void backbone(const JointVector& q, Backbone& out) const noexcept;

  /// Forget the warm start (next solve starts from zero torsion).
  void reset_guess() noexcept;

  const RobotDesign& design() const noexcept { return design_; }
  const SolverOptions& options() const noexcept { return options_; }

 private:
  Status solve_torsion(const JointVector& q, Vec3& uz0, int& iterations,
                       double& residual) const noexcept;
  Status solve_general(const JointVector& q, const Vec3& force_n, const ContactPlane* plane,
                       Eigen::Matrix<double, 6, 1>& y, int& iterations,
                       double& residual) const noexcept;
  int substeps(const JointVector& from, const JointVector& to) const noexcept;
  Status follow(const JointVector& from, const JointVector& to, Vec3& uz0, int& iterations,
                double& residual) const noexcept;
  void frame_at(const JointVector& q, const Vec3& uz0, TipState& out) const noexcept;
  void loaded_frame_at(const JointVector& q, const Vec3& force_n,
                       const Eigen::Matrix<double, 6, 1>& y, TipState& out) const noexcept;

  RobotDesign design_;
  SolverOptions options_;
  detail::TubeConst tubes_[kTubes] = {};
  Vec3 guess_uz_ = Vec3::Zero();
  Eigen::Matrix<double, 6, 1> guess_loaded_ = Eigen::Matrix<double, 6, 1>::Zero();
  bool has_loaded_guess_ = false;
  JointVector last_q_ = JointVector::Zero();
  bool has_last_ = false;
};

}  // namespace ogpoe::ctr
