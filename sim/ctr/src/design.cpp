// The published tube set and the joint limits (see design.hpp).
#include "ogpoe/ctr/design.hpp"

namespace ogpoe::ctr {

RobotDesign rucker2010_design() noexcept {
  RobotDesign d;
  // Geometry and curvature: Rucker, Jones & Webster 2010, Table I. E and G: the per-tube values
  // distributed with the open three-tube models of this robot (Khadem et al. 2018).
  d.tubes[0] = TubeParams{0.431, 0.103, 21.3, 1.10e-3, 0.70e-3, 6.4359738368e10, 2.5091302912e10};
  d.tubes[1] = TubeParams{0.332, 0.113, 13.108, 1.80e-3, 1.40e-3, 5.2548578304e10, 2.1467424256e10};
  d.tubes[2] = TubeParams{0.174, 0.134, 3.5, 2.40e-3, 2.00e-3, 4.7163091968e10, 2.9788923392e10};
  return d;
}

JointVector rucker2010_home() noexcept {
  JointVector q;
  q << -0.2858, -0.2025, -0.0945, 0.0, 0.0, 0.0;
  return q;
}

bool JointLimits::contains(const RobotDesign& d, const JointVector& q) const noexcept {
  if (!q.allFinite()) return false;
  const double tip1 = q[0] + d.tubes[0].length_m;
  const double tip2 = q[1] + d.tubes[1].length_m;
  const double tip3 = q[2] + d.tubes[2].length_m;
  constexpr double kEps = 1e-12;  // tolerate round-off of configurations built on the boundary
  if (tip3 < tip3_min_m - kEps || tip3 > tip3_max_m + kEps) return false;
  if (tip2 - tip3 < gap23_min_m - kEps || tip2 - tip3 > gap23_max_m + kEps) return false;
  if (tip1 - tip2 < gap12_min_m - kEps || tip1 - tip2 > gap12_max_m + kEps) return false;
  if (q[2] > kEps || q[1] > q[2] - carriage_gap_min_m + kEps ||
      q[0] > q[1] - carriage_gap_min_m + kEps)
    return false;
  for (int i = 3; i < 6; ++i)
    if (q[i] < alpha_min_rad - kEps || q[i] > alpha_max_rad + kEps) return false;
  return true;
}

JointVector JointLimits::from_tip_coordinates(const RobotDesign& d, double tip3_m, double gap23_m,
                                              double gap12_m, const Vec3& alpha_rad) noexcept {
  const double tip2 = tip3_m + gap23_m;
  const double tip1 = tip2 + gap12_m;
  JointVector q;
  q << tip1 - d.tubes[0].length_m, tip2 - d.tubes[1].length_m, tip3_m - d.tubes[2].length_m,
      alpha_rad.x(), alpha_rad.y(), alpha_rad.z();
  return q;
}

}  // namespace ogpoe::ctr
