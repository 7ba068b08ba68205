// Newton shooting drivers for the concentric-tube Cosserat model (see cosserat.hpp).
#include "ogpoe/ctr/cosserat.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace ogpoe::ctr {
namespace {

using detail::shoot;
using detail::ShotInput;
using detail::ShotOutput;

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;
template <int N>
using Mat = Eigen::Matrix<double, N, N>;

// Damped Newton on a square system: full steps when they reduce the max-norm residual, otherwise
// step halving (at most 8 times). `eval(y, r, J)` returns the residual and its exact Jacobian.
template <int N, class Eval>
Status newton(const Eval& eval, Vec<N>& y, int max_iterations, double tolerance, int& iterations,
              double& residual) noexcept {
  Vec<N> r, r_try, y_try;
  Mat<N> jac, jac_try;
  eval(y, r, jac);
  double norm = r.cwiseAbs().maxCoeff();
  for (int it = 0; it < max_iterations; ++it) {
    if (!std::isfinite(norm)) break;
    if (norm < tolerance) break;
    const Vec<N> dy = jac.partialPivLu().solve(-r);
    if (!dy.allFinite()) break;
    double t = 1.0;
    double n_try = std::numeric_limits<double>::infinity();
    for (int ls = 0; ls < 9; ++ls) {
      y_try = y + t * dy;
      eval(y_try, r_try, jac_try);
      n_try = r_try.cwiseAbs().maxCoeff();
      if (n_try < norm) break;
      t *= 0.5;
    }
    ++iterations;
    if (!(n_try < norm)) break;  // no descent along the Newton direction: give up this attempt
    y = y_try;
    r = r_try;
    jac = jac_try;
    norm = n_try;
  }
  residual = norm;
  return norm < tolerance ? Status::Ok : Status::OptimizerFailed;
}

constexpr int kLoadStages = 8;  // continuation stages for large loads / deep contact

Status check_joints(const JointVector& q) noexcept {
  if (!q.allFinite()) return Status::NonFiniteInput;
  // The transmission model (straight, uniformly twisted tube behind the plate) needs beta <= 0.
  for (int i = 0; i < kTubes; ++i)
    if (q[i] > 0.0) return Status::InvalidArgument;
  return Status::Ok;
}

}  // namespace

CosseratModel::CosseratModel(const RobotDesign& design, const SolverOptions& options) noexcept
    : design_(design), options_(options) {
  options_.steps_per_segment =
      std::clamp(options_.steps_per_segment, 1, SolverOptions::kMaxStepsPerSegment);
  options_.max_iterations = std::max(options_.max_iterations, 1);
  options_.max_substeps = std::clamp(options_.max_substeps, 1, SolverOptions::kMaxSubsteps);
  for (int i = 0; i < kTubes; ++i) {
    const TubeParams& t = design.tubes[static_cast<std::size_t>(i)];
    tubes_[i] = detail::TubeConst{t.length_m, t.curved_length_m, t.curvature_per_m,
                                  t.bending_stiffness(), t.torsional_stiffness()};
  }
}

void CosseratModel::reset_guess() noexcept {
  guess_uz_.setZero();
  has_last_ = false;
  guess_loaded_.setZero();
  has_loaded_guess_ = false;
}

void CosseratModel::torsion_residual(const JointVector& q, const Vec3& uz0, Vec3& r,
                                     Eigen::Matrix3d& dr_duz0) const noexcept {
  using D = Dual<3>;
  ShotInput<D> in{};
  for (int i = 0; i < 3; ++i) {
    in.beta[i] = D(q[i]);
    in.alpha[i] = D(q[3 + i]);
    in.uz0[i] = D::variable(uz0[i], i);
  }
  ShotOutput<D> out{};
  shoot<D, false, false>(tubes_, options_.steps_per_segment, in, out);
  for (int i = 0; i < 3; ++i) {
    r[i] = out.uz_tip[i].v;
    for (int j = 0; j < 3; ++j) dr_duz0(i, j) = out.uz_tip[i].d[j];
  }
}

Status CosseratModel::solve_torsion(const JointVector& q, Vec3& uz0, int& iterations,
                                    double& residual) const noexcept {
  auto eval = [&](const Vec<3>& y, Vec<3>& r, Mat<3>& jac) { torsion_residual(q, y, r, jac); };
  return newton<3>(eval, uz0, options_.max_iterations, options_.tolerance, iterations, residual);
}

void CosseratModel::frame_at(const JointVector& q, const Vec3& uz0, TipState& out) const noexcept {
  ShotInput<double> in{};
  for (int i = 0; i < 3; ++i) {
    in.beta[i] = q[i];
    in.alpha[i] = q[3 + i];
    in.uz0[i] = uz0[i];
  }
  ShotOutput<double> o{};
  shoot<double, true, false>(tubes_, options_.steps_per_segment, in, o);
  out.position_m = Vec3(o.p[0], o.p[1], o.p[2]);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) out.rotation(k, c) = o.R[3 * c + k];
  out.base_torsion_per_m = uz0;
}

int CosseratModel::substeps(const JointVector& from, const JointVector& to) const noexcept {
  const JointVector dq = to - from;
  const double n = std::max(dq.head<3>().cwiseAbs().maxCoeff() / options_.continuation_step_m,
                            dq.tail<3>().cwiseAbs().maxCoeff() / options_.continuation_step_rad);
  return std::clamp(static_cast<int>(std::ceil(n)), 1, options_.max_substeps);
}

Status CosseratModel::follow(const JointVector& from, const JointVector& to, Vec3& uz0,
                             int& iterations, double& residual) const noexcept {
  const int n = substeps(from, to);
  for (int k = 1; k <= n; ++k) {
    const JointVector qk =
        k == n ? to : JointVector(from + (static_cast<double>(k) / n) * (to - from));
    const Status s = solve_torsion(qk, uz0, iterations, residual);
    if (s != Status::Ok) return s;
  }
  return Status::Ok;
}

Status CosseratModel::solve(const JointVector& q, TipState& out) noexcept {
  const Status valid = check_joints(q);
  if (valid != Status::Ok) return valid;
  Vec3 uz = guess_uz_;
  int iterations = 0;
  double residual = 0.0;
  Status s = Status::OptimizerFailed;
  // Path following: the equilibrium is continued along the joint-space segment from the previous
  // configuration, so the model stays on the branch a continuously moving robot stays on.
  if (has_last_) s = follow(last_q_, q, uz, iterations, residual);
  if (s != Status::Ok && (options_.allow_cold_restart || !has_last_)) {
    // Canonical cold start: the tubes aligned at tube 3's angle have zero torsion exactly; open
    // the relative rotations from there (as if the robot had been rotated into q).
    JointVector aligned = q;
    aligned[3] = q[5];
    aligned[4] = q[5];
    uz.setZero();
    s = follow(aligned, q, uz, iterations, residual);
  }
  if (s != Status::Ok && options_.allow_cold_restart) {  // last resort: plain Newton from zero
    uz.setZero();
    s = solve_torsion(q, uz, iterations, residual);
  }
  out = TipState{};
  out.iterations = iterations;
  out.residual = residual;
  if (s != Status::Ok) {
    guess_uz_.setZero();
    has_last_ = false;
    return s;
  }
  guess_uz_ = uz;
  last_q_ = q;
  has_last_ = true;
  frame_at(q, uz, out);
  return Status::Ok;
}

Status CosseratModel::solve_general(const JointVector& q, const Vec3& force_n,
                                    const ContactPlane* plane, Vec<6>& y, int& iterations,
                                    double& residual) const noexcept {
  using D = Dual<6>;
  const double inv_kb = 1.0 / tubes_[0].kb;
  auto eval = [&](const Vec<6>& yy, Vec<6>& r, Mat<6>& jac) {
    ShotInput<D> in{};
    for (int i = 0; i < 3; ++i) {
      in.beta[i] = D(q[i]);
      in.alpha[i] = D(q[3 + i]);
      in.uz0[i] = D::variable(yy[i], i);
    }
    in.mxy0[0] = D::variable(yy[3], 3);
    in.mxy0[1] = D::variable(yy[4], 4);
    const D f = D::variable(yy[5], 5);
    for (int k = 0; k < 3; ++k) {
      in.force[k] = D(force_n[k]);
      if (plane != nullptr) in.force[k] += f * plane->normal[k];
    }
    ShotOutput<D> out{};
    shoot<D, true, true>(tubes_, options_.steps_per_segment, in, out);
    D res[6];
    for (int i = 0; i < 3; ++i) res[i] = out.uz_tip[i];
    res[3] = out.m_tip_xy[0] * inv_kb;  // bending moment as a curvature (1/m)
    res[4] = out.m_tip_xy[1] * inv_kb;
    if (plane != nullptr) {
      // Penalty contact: f / k_c equals the penetration of the deformed tip (m).
      D pen = D(plane->offset_m);
      for (int k = 0; k < 3; ++k) pen -= plane->normal[k] * out.p[k];
      // In mm: the damped-Newton merit is a max-norm, and a 1 mm contact mismatch weighs like a
      // 1/m curvature mismatch (which moves the tip by millimetres on this robot).
      res[5] = (f * (1.0 / plane->stiffness_n_per_m) - pen) * 1e3;
    } else {
      res[5] = f;  // no contact unknown: pin it at zero
    }
    for (int i = 0; i < 6; ++i) {
      r[i] = res[i].v;
      for (int j = 0; j < 6; ++j) jac(i, j) = res[i].d[j];
    }
  };
  return newton<6>(eval, y, options_.max_iterations, options_.tolerance, iterations, residual);
}

void CosseratModel::loaded_frame_at(const JointVector& q, const Vec3& force_n, const Vec<6>& y,
                                    TipState& out) const noexcept {
  ShotInput<double> in{};
  for (int i = 0; i < 3; ++i) {
    in.beta[i] = q[i];
    in.alpha[i] = q[3 + i];
    in.uz0[i] = y[i];
    in.force[i] = force_n[i];
  }
  in.mxy0[0] = y[3];
  in.mxy0[1] = y[4];
  ShotOutput<double> o{};
  shoot<double, true, true>(tubes_, options_.steps_per_segment, in, o);
  out.position_m = Vec3(o.p[0], o.p[1], o.p[2]);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) out.rotation(k, c) = o.R[3 * c + k];
  out.base_torsion_per_m = y.head<3>();
  out.base_moment_nm = y.segment<2>(3);
  out.tip_force_n = force_n;
}

void CosseratModel::loaded_residual(const JointVector& q, const Vec3& tip_force_n,
                                    const Eigen::Matrix<double, 5, 1>& y,
                                    Eigen::Matrix<double, 5, 1>& r,
                                    Eigen::Matrix<double, 5, 5>& jac) const noexcept {
  using D = Dual<5>;
  ShotInput<D> in{};
  for (int i = 0; i < 3; ++i) {
    in.beta[i] = D(q[i]);
    in.alpha[i] = D(q[3 + i]);
    in.uz0[i] = D::variable(y[i], i);
    in.force[i] = D(tip_force_n[i]);
  }
  in.mxy0[0] = D::variable(y[3], 3);
  in.mxy0[1] = D::variable(y[4], 4);
  ShotOutput<D> out{};
  shoot<D, true, true>(tubes_, options_.steps_per_segment, in, out);
  const double inv_kb = 1.0 / tubes_[0].kb;
  D res[5] = {out.uz_tip[0], out.uz_tip[1], out.uz_tip[2], out.m_tip_xy[0] * inv_kb,
              out.m_tip_xy[1] * inv_kb};
  for (int i = 0; i < 5; ++i) {
    r[i] = res[i].v;
    for (int j = 0; j < 5; ++j) jac(i, j) = res[i].d[j];
  }
}

Status CosseratModel::solve_loaded(const JointVector& q, const Vec3& tip_force_n,
                                   TipState& out) noexcept {
  if (!tip_force_n.allFinite()) return Status::NonFiniteInput;
  TipState free_tip;
  const Status fs = solve(q, free_tip);
  if (fs != Status::Ok) return fs;
  int iterations = free_tip.iterations;
  double residual = 0.0;
  // Initial guess: free torsion, and the base moment that balances F at the free tip
  // (m(0) = p(L) x F when the shape does not change).
  Vec<6> y;
  y.head<3>() = free_tip.base_torsion_per_m;
  const Vec3 m0 = free_tip.position_m.cross(tip_force_n);
  y[3] = m0.x();
  y[4] = m0.y();
  y[5] = 0.0;
  Status s = solve_general(q, tip_force_n, nullptr, y, iterations, residual);
  if (s != Status::Ok) {
    // Large loads: continue in the load magnitude from free space.
    y.setZero();
    y.head<3>() = free_tip.base_torsion_per_m;
    s = Status::Ok;
    for (int k = 1; k <= kLoadStages && s == Status::Ok; ++k) {
      const Vec3 fk = (static_cast<double>(k) / kLoadStages) * tip_force_n;
      s = solve_general(q, fk, nullptr, y, iterations, residual);
    }
  }
  out = TipState{};
  out.iterations = iterations;
  out.residual = residual;
  if (s != Status::Ok) return s;
  loaded_frame_at(q, tip_force_n, y, out);
  out.iterations = iterations;
  out.residual = residual;
  return Status::Ok;
}

Status CosseratModel::solve_contact(const JointVector& q, const ContactPlane& plane,
                                    TipState& out) noexcept {
  if (!plane.normal.allFinite() || !std::isfinite(plane.offset_m) ||
      !(plane.stiffness_n_per_m > 0.0) || std::abs(plane.normal.norm() - 1.0) > 1e-9)
    return Status::InvalidArgument;
  TipState free_tip;
  const Status fs = solve(q, free_tip);
  if (fs != Status::Ok) return fs;
  if (plane.penetration_m(free_tip.position_m) <= 0.0) {
    out = free_tip;
    has_loaded_guess_ = false;
    return Status::Ok;
  }
  int iterations = free_tip.iterations;
  double residual = 0.0;
  Vec<6> y;
  Status s = Status::OptimizerFailed;
  if (has_loaded_guess_) {  // continuing contact along a path: start from the last equilibrium
    y = guess_loaded_;
    s = solve_general(q, Vec3::Zero(), &plane, y, iterations, residual);
  }
  if (s != Status::Ok) {
    y.setZero();
    y.head<3>() = free_tip.base_torsion_per_m;
    s = solve_general(q, Vec3::Zero(), &plane, y, iterations, residual);
  }
  if (s != Status::Ok) {
    // Deep contact: continue in the depth of the plane from just touching the free tip.
    const double depth = plane.penetration_m(free_tip.position_m);
    y.setZero();
    y.head<3>() = free_tip.base_torsion_per_m;
    ContactPlane stage = plane;
    for (int k = 1; k <= kLoadStages; ++k) {
      stage.offset_m = plane.offset_m - depth * (1.0 - static_cast<double>(k) / kLoadStages);
      s = solve_general(q, Vec3::Zero(), &stage, y, iterations, residual);
      if (s != Status::Ok) break;
    }
  }
  out = TipState{};
  out.iterations = iterations;
  out.residual = residual;
  if (s != Status::Ok) {
    has_loaded_guess_ = false;
    return s;
  }
  if (y[5] <= 0.0) {  // the obstacle would have to pull: the contact is not active
    out = free_tip;
    has_loaded_guess_ = false;
    return Status::Ok;
  }
  guess_loaded_ = y;
  has_loaded_guess_ = true;
  loaded_frame_at(q, y[5] * plane.normal, y, out);
  out.iterations = iterations;
  out.residual = residual;
  out.in_contact = true;
  return Status::Ok;
}

Status CosseratModel::tip_jacobian(const JointVector& q,
                                   Eigen::Matrix<double, 3, 6>& jac) noexcept {
  TipState tip;
  const Status s = solve(q, tip);
  if (s != Status::Ok) return s;
  using D = Dual<9>;
  ShotInput<D> in{};
  for (int i = 0; i < 3; ++i) {
    in.beta[i] = D::variable(q[i], i);
    in.alpha[i] = D::variable(q[3 + i], 3 + i);
    in.uz0[i] = D::variable(tip.base_torsion_per_m[i], 6 + i);
  }
  ShotOutput<D> out{};
  shoot<D, true, false>(tubes_, options_.steps_per_segment, in, out);
  // r(q, y*(q)) = 0  =>  dy*/dq = -R_y^-1 R_q;  dp/dq = P_q + P_y dy*/dq.
  Eigen::Matrix3d r_y, p_y;
  Eigen::Matrix<double, 3, 6> r_q, p_q;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 6; ++j) {
      r_q(i, j) = out.uz_tip[i].d[j];
      p_q(i, j) = out.p[i].d[j];
    }
    for (int j = 0; j < 3; ++j) {
      r_y(i, j) = out.uz_tip[i].d[6 + j];
      p_y(i, j) = out.p[i].d[6 + j];
    }
  }
  jac = p_q - p_y * r_y.partialPivLu().solve(r_q);
  return Status::Ok;
}

void CosseratModel::backbone(const JointVector& q, Backbone& out) const noexcept {
  ShotInput<double> in{};
  for (int i = 0; i < 3; ++i) {
    in.beta[i] = q[i];
    in.alpha[i] = q[3 + i];
    in.uz0[i] = guess_uz_[i];
  }
  ShotOutput<double> o{};
  double pts[3 * Backbone::kCapacity];
  shoot<double, true, false>(tubes_, options_.steps_per_segment, in, o, pts);
  out.count = 6 * options_.steps_per_segment + 1;
  for (int k = 0; k < out.count; ++k) {
    const double* p = pts + 3 * static_cast<std::ptrdiff_t>(k);
    out.points_m[k] = Vec3(p[0], p[1], p[2]);
  }
}

}  // namespace ogpoe::ctr
