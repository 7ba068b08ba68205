// Joint-space trajectories for the CTR experiments (the paper's Section V):
//  - initial samples near home (+-2.5 mm translations, +-5 deg rotations);
//  - a smooth, periodic 600-point trajectory that covers much of the workspace within the limits;
//  - a planar triangle traced by the true robot's tip (inverse kinematics on its static map).
#pragma once

#include <cstdint>

#include "ogpoe/ctr/design.hpp"
#include "ogpoe/ctr/true_robot.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe::ctr {

inline constexpr int kInitialSamples = 50;
inline constexpr int kWorkspacePoints = 600;

/// `count` configurations: home + uniform(+-dbeta) on each translation, uniform(+-dalpha) on each
/// rotation. Deterministic for a seed.
void near_home_samples(const JointVector& home, std::uint64_t seed, JointVector* out, int count,
                       double dbeta_m = 2.5e-3,
                       double dalpha_rad = 5.0 * 3.14159265358979 / 180.0) noexcept;

/// Smooth closed joint-space path through `count` points (a sum of integer-frequency sinusoids in
/// the limits' tip coordinates, so telescoping order holds by construction). Point k and k+1 differ
/// by at most `max_step()` per joint, and point count-1 joins point 0 smoothly (two passes).
void workspace_trajectory(const RobotDesign& d, const JointLimits& lim, JointVector* out,
                          int count = kWorkspacePoints) noexcept;

/// Damped-least-squares IK on the true robot's static map (scaled joints, limits enforced):
/// moves q (warm start in, solution out) until the tip is within tol of target.
Status inverse_kinematics(TrueRobot& robot, const JointLimits& lim, const Vec3& target_m,
                          JointVector& q, double tol_m = 1e-5, int max_iterations = 60) noexcept;

/// A planar triangle: vertices (world frame), traversed v0 -> v1 -> v2 -> v0 with
/// `points_per_edge` points per edge (3 * points_per_edge points, the first is v0).
struct Triangle {
  Vec3 vertices_m[3];
  int points_per_edge = 100;
  int count() const noexcept { return 3 * points_per_edge; }
  Vec3 point(int k) const noexcept;
};

/// Joint values at the centre of the experiments' triangle (tip coordinates mid-range).
JointVector triangle_center_joints(const RobotDesign& d) noexcept;
/// The experiments' triangle: equilateral (circumradius 12 mm) in the plane z = const through
/// the true robot's tip at `center`, around that tip.
Triangle default_triangle(TrueRobot& robot, const JointVector& center) noexcept;

/// Joint commands whose true (unloaded) tip traces the triangle: IK from `start`, warm-started
/// point to point. `q_out` receives triangle.count() commands; `tip_targets` (optional) the points.
Status triangle_trajectory(TrueRobot& robot, const JointLimits& lim, const Triangle& tri,
                           const JointVector& start, JointVector* q_out,
                           Vec3* tip_targets = nullptr) noexcept;

/// An obstacle across the triangle: a plane parallel to the z axis that cuts off `depth_m` of the
/// corner at vertex 1 (normal from that vertex towards the centroid).
ContactPlane triangle_obstacle(const Triangle& tri, double depth_m = 8e-3,
                               double stiffness_n_per_m = 5000.0) noexcept;

}  // namespace ogpoe::ctr
