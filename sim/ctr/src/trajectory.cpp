// Experiment trajectories (see trajectory.hpp).
#include "ogpoe/ctr/trajectory.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "ogpoe/ctr/em_sensor.hpp"

namespace ogpoe::ctr {
namespace {
constexpr double kTwoPi = 6.283185307179586;

// IK works in scaled "natural" coordinates z, dq = S dz: one unit is 1 mm of a limit coordinate
// (outer tip position, gap 2-3, gap 1-2: these have box limits, so an active set is simple), or
// 0.05 rad of common rotation of the whole set (turns the shape rigidly about the axis), or 0.01
// rad of relative rotation of tube 1 or 2 against tube 3 (deforms the shape strongly and
// nonlinearly, so it is made expensive).
Eigen::Matrix<double, 6, 6> ik_scaling() noexcept {
  Eigen::Matrix<double, 6, 6> s = Eigen::Matrix<double, 6, 6>::Zero();
  // beta_3 = tip3 - L3, beta_2 = tip3 + gap23 - L2, beta_1 = tip3 + gap23 + gap12 - L1.
  s(0, 0) = s(0, 1) = s(0, 2) = 1e-3;
  s(1, 0) = s(1, 1) = 1e-3;
  s(2, 0) = 1e-3;
  for (int i = 3; i < 6; ++i) s(i, 3) = 0.05;
  s(3, 4) = 0.01;
  s(4, 5) = 0.01;
  return s;
}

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
  // Translations use 90 % of their range. The rotations are a common rotation of the whole set
  // (which turns the shape about the insertion axis without deforming it) over 55 % of the range,
  // plus relative rotations of tubes 1 and 2 against tube 3 of at most +-0.4 pi: larger relative
  // angles approach the elastic-instability region of this tube set, where the tip moves several
  // mm per degree of rotation (snapping).
  constexpr double kFill = 0.9;
  constexpr double kCommonFill = 0.55;
  constexpr double kRelativeAmplitude = 0.4 * 3.14159265358979;
  const double alpha_span = 0.5 * (lim.alpha_max_rad - lim.alpha_min_rad);
  const double alpha_mid = 0.5 * (lim.alpha_max_rad + lim.alpha_min_rad);
  for (int k = 0; k < count; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(count);
    const double tip3 = wave(lim.tip3_min_m, lim.tip3_max_m, kFill, 2, 0.3, t);
    const double g23 = wave(lim.gap23_min_m, lim.gap23_max_m, kFill, 3, 1.1, t);
    const double g12 = wave(lim.gap12_min_m, lim.gap12_max_m, kFill, 5, 2.0, t);
    const double common = alpha_mid + kCommonFill * alpha_span * std::sin(kTwoPi * 1 * t + 0.4);
    const Vec3 a(common + kRelativeAmplitude * std::sin(kTwoPi * 3 * t + 2.2),
                 common + kRelativeAmplitude * std::sin(kTwoPi * 2 * t + 4.0), common);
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
    // Minimum-norm damped step in the scaled coordinates, dz = Js^T (Js Js^T + lambda^2 I)^-1 e,
    // with limit coordinates that sit on a bound and would be pushed through it removed.
    const Eigen::Matrix<double, 6, 6> scaling = ik_scaling();
    Eigen::Matrix<double, 3, 6> js = jac * scaling;
    const double lambda2 = 1e-10;  // (m per scaled unit)^2: JsJs^T ~ 1e-6, so only near-singular
    const double tip3 = q[2] + d.tubes[2].length_m;
    const double tip2 = q[1] + d.tubes[1].length_m;
    const double tip1 = q[0] + d.tubes[0].length_m;
    const double x[3] = {tip3, tip2 - tip3, tip1 - tip2};
    const double lo[3] = {lim.tip3_min_m, lim.gap23_min_m, lim.gap12_min_m};
    const double hi[3] = {lim.tip3_max_m, lim.gap23_max_m, lim.gap12_max_m};
    JointVector dq_s = JointVector::Zero();
    for (int pass = 0; pass < 4; ++pass) {
      const Eigen::Matrix3d a = js * js.transpose() + lambda2 * Eigen::Matrix3d::Identity();
      dq_s = js.transpose() * a.ldlt().solve(e);
      bool changed = false;
      for (int j = 0; j < 3; ++j) {
        const bool blocked =
            (x[j] <= lo[j] + 1e-9 && dq_s[j] < 0.0) || (x[j] >= hi[j] - 1e-9 && dq_s[j] > 0.0);
        if (blocked && js.col(j).squaredNorm() > 0.0) {
          js.col(j).setZero();
          changed = true;
        }
      }
      if (!changed) break;
    }
    // Trust region: at most 2 scaled units (2 mm / 0.1 rad) per iteration keeps the linearisation
    // valid and the path continuous; backtrack by halving if the error does not drop.
    const double big = dq_s.cwiseAbs().maxCoeff();
    if (big > 2.0) dq_s *= 2.0 / big;
    const JointVector dq = scaling * dq_s;
    JointVector q_new;
    Vec3 tip_new;
    double t = 1.0;
    bool improved = false;
    for (int ls = 0; ls < 6 && !improved; ++ls, t *= 0.5) {
      q_new = project(d, lim, q + t * dq);
      s = robot.static_tip(q_new, tip_new);
      if (s != Status::Ok) return s;
      improved = (target_m - tip_new).norm() < e.norm();
    }
    if (!improved) return Status::OptimizerFailed;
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

JointVector triangle_center_joints(const RobotDesign& d) noexcept {
  // Mid-range translations and a moderate relative rotation: every limit coordinate is far from
  // its bounds and the Jacobian has full rank.
  return JointLimits::from_tip_coordinates(d, 0.075, 0.0425, 0.0165, Vec3(0.4, -0.4, 0.0));
}

Triangle default_triangle(TrueRobot& robot, const JointVector& center) noexcept {
  Vec3 c = Vec3::Zero();
  robot.static_tip(center, c);
  // Equilateral, circumradius 12 mm, in the plane through the centre tip normal to the base z
  // axis (the largest such triangle the limits admit around this centre, with margin).
  constexpr double kRadius = 12e-3;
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
