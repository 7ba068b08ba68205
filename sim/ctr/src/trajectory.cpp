// Experiment trajectories (see trajectory.hpp).
#include "ogpoe/ctr/trajectory.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "ogpoe/ctr/em_sensor.hpp"

namespace ogpoe::ctr {
namespace {
constexpr double kTwoPi = 6.283185307179586;

// Joint scaling for IK: 1 mm of translation weighs like 0.05 rad (~3 deg) of rotation.
const JointVector kIkScale = (JointVector() << 1e-3, 1e-3, 1e-3, 0.05, 0.05, 0.05).finished();

// Projects q into the limits by clamping the tip coordinates and rotations.
JointVector project(const RobotDesign& d, const JointLimits& lim, const JointVector& q) noexcept {
  const double tip1 = q[0] + d.tubes[0].length_m;
  const double tip2 = q[1] + d.tubes[1].length_m;
  const double tip3 = q[2] + d.tubes[2].length_m;
  const double t3 = std::clamp(tip3, lim.tip3_min_m, lim.tip3_max_m);
  const double g23 = std::clamp(tip2 - tip3, lim.gap23_min_m, lim.gap23_max_m);
  const double g12 = std::clamp(tip1 - tip2, lim.gap12_min_m, lim.gap12_max_m);
  Vec3 a = q.tail<3>();
  for (int i = 0; i < 3; ++i) a[i] = std::clamp(a[i], lim.alpha_min_rad, lim.alpha_max_rad);
  return JointLimits::from_tip_coordinates(d, t3, g23, g12, a);
}
}  // namespace

void near_home_samples(const JointVector& home, std::uint64_t seed, JointVector* out, int count,
                       double dbeta_m, double dalpha_rad) noexcept {
  Rng rng(seed);
  for (int k = 0; k < count; ++k) {
    JointVector q = home;
    for (int i = 0; i < 3; ++i) q[i] += dbeta_m * (2.0 * rng.uniform() - 1.0);
    for (int i = 3; i < 6; ++i) q[i] += dalpha_rad * (2.0 * rng.uniform() - 1.0);
    out[k] = q;
  }
}

void workspace_trajectory(const RobotDesign& d, const JointLimits& lim, JointVector* out,
                          int count) noexcept {
  // Integer frequencies make the path periodic over `count` points; incommensurate-looking
  // combinations (2,3,5 for the translations; 1,2,3 for the rotations) spread it over the space.
  auto wave = [](double lo, double hi, double fill, int freq, double phase, double t) {
    const double mid = 0.5 * (lo + hi);
    const double amp = 0.5 * (hi - lo) * fill;
    return mid + amp * std::sin(kTwoPi * freq * t + phase);
  };
  constexpr double kFill = 0.9;
  const double alpha_span = 0.5 * (lim.alpha_max_rad - lim.alpha_min_rad);
  const double alpha_mid = 0.5 * (lim.alpha_max_rad + lim.alpha_min_rad);
  for (int k = 0; k < count; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(count);
    const double tip3 = wave(lim.tip3_min_m, lim.tip3_max_m, kFill, 2, 0.3, t);
    const double g23 = wave(lim.gap23_min_m, lim.gap23_max_m, kFill, 3, 1.1, t);
    const double g12 = wave(lim.gap12_min_m, lim.gap12_max_m, kFill, 5, 2.0, t);
    const Vec3 a(alpha_mid + kFill * alpha_span * std::sin(kTwoPi * 1 * t + 0.4),
                 alpha_mid + kFill * alpha_span * std::sin(kTwoPi * 2 * t + 2.2),
                 alpha_mid + kFill * alpha_span * std::sin(kTwoPi * 1 * t + 4.0));
    out[k] = JointLimits::from_tip_coordinates(d, tip3, g23, g12, a);
  }
}

Status inverse_kinematics(TrueRobot& robot, const JointLimits& lim, const Vec3& target_m,
                          JointVector& q, double tol_m, int max_iterations) noexcept {
  const RobotDesign& d = robot.true_design();
  Vec3 tip;
  Status s = robot.static_tip(q, tip);
  if (s != Status::Ok) return s;
  for (int it = 0; it < max_iterations; ++it) {
    const Vec3 e = target_m - tip;
    if (e.norm() < tol_m) return Status::Ok;
    Eigen::Matrix<double, 3, 6> jac;
    s = robot.static_jacobian(q, jac);
    if (s != Status::Ok) return s;
    // Minimum-norm damped step in scaled joints: dq_s = Js^T (Js Js^T + lambda^2 I)^-1 e.
    const Eigen::Matrix<double, 3, 6> js = jac * kIkScale.asDiagonal();
    const double lambda2 = 1e-6;  // (1 mm / scaled unit)^2 x 1e-6: negligible away from singularity
    const Eigen::Matrix3d a = js * js.transpose() + lambda2 * Eigen::Matrix3d::Identity();
    const JointVector dq = kIkScale.asDiagonal() * (js.transpose() * a.ldlt().solve(e));
    JointVector q_new = project(d, lim, q + dq);
    Vec3 tip_new;
    s = robot.static_tip(q_new, tip_new);
    if (s != Status::Ok) return s;
    if ((target_m - tip_new).norm() >= e.norm()) {  // halve once; then accept what we have
      q_new = project(d, lim, q + 0.5 * dq);
      s = robot.static_tip(q_new, tip_new);
      if (s != Status::Ok) return s;
      if ((target_m - tip_new).norm() >= e.norm()) return Status::OptimizerFailed;
    }
    q = q_new;
    tip = tip_new;
  }
  return (target_m - tip).norm() < tol_m ? Status::Ok : Status::OptimizerFailed;
}

Vec3 Triangle::point(int k) const noexcept {
  const int edge = std::clamp(k / points_per_edge, 0, 2);
  const double t =
      static_cast<double>(k - edge * points_per_edge) / static_cast<double>(points_per_edge);
  const Vec3& a = vertices_m[edge];
  const Vec3& b = vertices_m[(edge + 1) % 3];
  return a + t * (b - a);
}

Triangle default_triangle(TrueRobot& robot, const JointVector& home) noexcept {
  Vec3 c = Vec3::Zero();
  robot.static_tip(home, c);
  // Equilateral, circumradius 15 mm, in the plane through the home tip normal to the base z axis.
  constexpr double kRadius = 15e-3;
  Triangle tri;
  for (int i = 0; i < 3; ++i) {
    const double ang = kTwoPi * static_cast<double>(i) / 3.0 + 0.5 * kTwoPi / 4.0;
    tri.vertices_m[i] = c + kRadius * Vec3(std::cos(ang), std::sin(ang), 0.0);
  }
  return tri;
}

Status triangle_trajectory(TrueRobot& robot, const JointLimits& lim, const Triangle& tri,
                           const JointVector& start, JointVector* q_out,
                           Vec3* tip_targets) noexcept {
  JointVector q = start;
  for (int k = 0; k < tri.count(); ++k) {
    const Vec3 target = tri.point(k);
    const Status s = inverse_kinematics(robot, lim, target, q);
    if (s != Status::Ok) return s;
    q_out[k] = q;
    if (tip_targets != nullptr) tip_targets[k] = target;
  }
  return Status::Ok;
}

ContactPlane triangle_obstacle(const Triangle& tri, double depth_m,
                               double stiffness_n_per_m) noexcept {
  const Vec3 centroid = (tri.vertices_m[0] + tri.vertices_m[1] + tri.vertices_m[2]) / 3.0;
  Vec3 n = centroid - tri.vertices_m[1];
  n.z() = 0.0;
  n.normalize();
  ContactPlane p;
  p.normal = n;  // out of the obstacle, towards the triangle's inside
  p.offset_m = n.dot(tri.vertices_m[1]) + depth_m;
  p.stiffness_n_per_m = stiffness_n_per_m;
  return p;
}

}  // namespace ogpoe::ctr
