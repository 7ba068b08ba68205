// Tube design, joint vector and joint limits of the simulated three-tube concentric-tube robot.
//
// Conventions (Rucker, Jones & Webster 2010, IEEE T-RO 26(5)): tube 1 is the innermost (longest)
// tube, tube 3 the outermost. Arc length s = 0 is the front plate of the actuation unit; tube i
// occupies s in [beta_i, beta_i + L_i] with beta_i <= 0 (its base is held by a carriage behind the
// plate) and is precurved over its distal `curved_length_m`. The joint vector is
//   q = [beta_1, beta_2, beta_3, alpha_1, alpha_2, alpha_3]   (m, m, m, rad, rad, rad)
// where alpha_i is the rotation applied at the tube's base (s = beta_i).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace ogpoe::ctr {

inline constexpr int kTubes = 3;
using JointVector = Eigen::Matrix<double, 6, 1>;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// One precurved superelastic tube: straight, then a constant-curvature distal arc.
struct TubeParams {
  double length_m = 0.0;         ///< total length L_i (transmission + exposed)
  double curved_length_m = 0.0;  ///< distal precurved length
  double curvature_per_m = 0.0;  ///< precurvature kappa_i about the tube's material x-axis
  double outer_diameter_m = 0.0;
  double inner_diameter_m = 0.0;
  double youngs_modulus_pa = 0.0;  ///< E_i
  double shear_modulus_pa = 0.0;   ///< G_i

  /// Second moment of area I = pi/64 (OD^4 - ID^4).
  double area_moment_m4() const noexcept {
    const double od2 = outer_diameter_m * outer_diameter_m;
    const double id2 = inner_diameter_m * inner_diameter_m;
    return kPi / 64.0 * (od2 * od2 - id2 * id2);
  }
  /// Bending stiffness k_ib = E I [N m^2].
  double bending_stiffness() const noexcept { return youngs_modulus_pa * area_moment_m4(); }
  /// Torsional stiffness k_it = G J with J = 2 I [N m^2].
  double torsional_stiffness() const noexcept { return shear_modulus_pa * 2.0 * area_moment_m4(); }

  static constexpr double kPi = 3.14159265358979323846;
};

struct RobotDesign {
  std::array<TubeParams, kTubes> tubes{};
};

/// The three-tube prototype of Rucker, Jones & Webster 2010 (IEEE T-RO 26(5):769-780, Table I):
/// lengths 431/332/174 mm, precurved lengths 103/113/134 mm, curvatures 21.3/13.108/3.5 1/m,
/// ID/OD 0.70/1.10, 1.40/1.80, 2.00/2.40 mm; per-tube E and G as distributed with the open
/// three-tube models of this robot (Khadem et al. 2018). See docs/ctr.md.
RobotDesign rucker2010_design() noexcept;

/// Home configuration of that prototype (tube tips at 145.2, 129.5, 79.5 mm, all rotations 0).
JointVector rucker2010_home() noexcept;

/// Joint limits expressed as the actuation unit sees them: the outer tube's tip position range and
/// the exposed lengths between consecutive tube tips (telescoping order: tube 1's tip beyond
/// tube 2's beyond tube 3's), carriage order behind the plate, and rotation ranges.
struct JointLimits {
  double tip3_min_m = 0.060;  ///< outer tube tip, beta_3 + L_3
  double tip3_max_m = 0.090;
  double gap23_min_m = 0.030;  ///< (beta_2 + L_2) - (beta_3 + L_3)
  double gap23_max_m = 0.055;
  double gap12_min_m = 0.008;  ///< (beta_1 + L_1) - (beta_2 + L_2)
  double gap12_max_m = 0.025;
  double carriage_gap_min_m = 0.010;  ///< beta_{i+1} - beta_i: carriages cannot overlap
  double alpha_min_rad = -TubeParams::kPi;
  double alpha_max_rad = TubeParams::kPi;

  /// Whether q respects every limit for the given design (tube lengths define the tips).
  bool contains(const RobotDesign& d, const JointVector& q) const noexcept;
  /// Builds q from the tip-space coordinates used by the limits (tip3, gap23, gap12, alphas).
  static JointVector from_tip_coordinates(const RobotDesign& d, double tip3_m, double gap23_m,
                                          double gap12_m, const Vec3& alpha_rad) noexcept;
};

}  // namespace ogpoe::ctr
