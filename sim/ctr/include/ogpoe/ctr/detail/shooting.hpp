// The shooting map of the concentric-tube Cosserat model, templated on the scalar (double or Dual).
//
// Model: Rucker, Jones & Webster 2010 (IEEE T-RO 26(5)), written in a Bishop (twist-free) backbone
// frame as in Gilbert, Hendrick & Webster 2016 (IEEE T-RO 32(1)). States along arc length s:
//   psi_i   angle of tube i's material frame about the backbone z-axis       psi_i' = u_iz
//   u_iz    torsional curvature of tube i         u_iz' = -(k_ib/k_it) kappa_i u_iy   (Rucker eq.
//   11
//           with u_i* = [kappa_i 0 0], no distributed moment)
//   p, R    backbone position and frame            p' = R e3,  R' = R [u_b]x,  u_bz = 0
//   m       internal moment (global frame)         m' = -p' x n,  n = F (only a tip point force)
// The backbone bending curvature is the stiffness-weighted mean of the rotated precurvatures plus
// the elastic response to the internal moment (Rucker eq. 10 projected on xy):
//   u_b,xy = K^-1 [ (R^T m)_xy + sum_i k_ib R_z(psi_i) u_i*,xy ],  K = sum over tubes present.
// Boundary conditions: psi_i(0) = alpha_i - beta_i u_iz(0) (uniform twist of the straight
// transmission s in [beta_i, 0]), p(0) = 0, R(0) = I, m(0) = [m_x0, m_y0, sum k_it u_iz(0)];
// at each tube's tip u_iz(beta_i + L_i) = 0, and at the distal end m = 0 (bending part checked).
// Without force m is identically zero, so the free-space problem reduces to the six torsion states.
//
// The arc is cut at every precurvature start and tube tip (at most 7 breakpoints, 6 segments); each
// segment gets the same fixed number of RK4 steps, so the cost is independent of the configuration.
#pragma once

#include <cmath>

#include "ogpoe/ctr/dual.hpp"

namespace ogpoe::ctr::detail {

struct TubeConst {
  double length_m;
  double curved_length_m;
  double curvature_per_m;
  double kb;  ///< E I
  double kt;  ///< G J
};

template <class T>
struct ShotInput {
  T beta[3];
  T alpha[3];
  T uz0[3];
  T mxy0[2];   ///< bending moment at s = 0 (base frame), only with kMoment
  T force[3];  ///< tip force (global = base frame), only with kMoment
};

template <class T>
struct ShotOutput {
  T uz_tip[3];    ///< u_iz at tube i's tip: the torsion residuals
  T m_tip_xy[2];  ///< (R^T m)_xy at the distal end: the bending-moment residual (kMoment)
  T p[3];         ///< distal end position (kFrame)
  T R[9];         ///< distal frame, columns x, y, z (kFrame)
};

/// Per-segment constants (decided from the breakpoint values; piecewise constant in s).
struct SegmentCoeffs {
  bool present[3];
  bool curved[3];
  double w[3];   ///< k_ib kappa_i / K: weight of tube i's rotated precurvature in u_b
  double c[3];   ///< k_ib kappa_i / k_it: torsion coupling
  double inv_k;  ///< 1 / K
};

constexpr int state_size(bool frame, bool moment) {
  return moment ? 21 : (frame ? 18 : 6);
}

// State layout: psi 0..2, uz 3..5, p 6..8, R columns x 9..11, y 12..14, z 15..17, m 18..20.
template <class T, bool kFrame, bool kMoment>
inline void derivative(const SegmentCoeffs& sg, const T* x, const T* force, T* dx) noexcept {
  using std::cos;
  using std::sin;
  T ubx(0.0), uby(0.0);
  T cs[3], sn[3];
  for (int i = 0; i < 3; ++i) {
    if (sg.curved[i]) {
      cs[i] = cos(x[i]);
      sn[i] = sin(x[i]);
      ubx += sg.w[i] * cs[i];
      uby += sg.w[i] * sn[i];
    }
  }
  if constexpr (kMoment) {
    const T* cx = x + 9;
    const T* cy = x + 12;
    const T* m = x + 18;
    ubx += (cx[0] * m[0] + cx[1] * m[1] + cx[2] * m[2]) * sg.inv_k;
    uby += (cy[0] * m[0] + cy[1] * m[1] + cy[2] * m[2]) * sg.inv_k;
  }
  for (int i = 0; i < 3; ++i) {
    dx[i] = sg.present[i] ? x[3 + i] : T(0.0);
    if (sg.curved[i]) {
      const T uiy = cs[i] * uby - sn[i] * ubx;  // tube-frame y curvature: R_z(-psi_i) u_b
      dx[3 + i] = -sg.c[i] * uiy;
    } else {
      dx[3 + i] = T(0.0);
    }
  }
  if constexpr (kFrame) {
    const T* cx = x + 9;
    const T* cy = x + 12;
    const T* cz = x + 15;
    for (int k = 0; k < 3; ++k) {
      dx[6 + k] = cz[k];
      dx[9 + k] = -uby * cz[k];
      dx[12 + k] = ubx * cz[k];
      dx[15 + k] = uby * cx[k] - ubx * cy[k];
    }
  }
  if constexpr (kMoment) {
    const T* cz = x + 15;
    // m' = -p' x F = F x cz
    dx[18] = force[1] * cz[2] - force[2] * cz[1];
    dx[19] = force[2] * cz[0] - force[0] * cz[2];
    dx[20] = force[0] * cz[1] - force[1] * cz[0];
  }
}

/// Integrates the model from s = 0 to the distal end. `record` (optional, double only) receives
/// the backbone position after every step (3 doubles each, 6 * steps + 1 points including s = 0).
template <class T, bool kFrame, bool kMoment>
inline void shoot(const TubeConst* tubes, int steps, const ShotInput<T>& in, ShotOutput<T>& out,
                  double* record = nullptr) noexcept {
  static_assert(kFrame || !kMoment, "the moment states need the frame");
  constexpr int kN = state_size(kFrame, kMoment);
  constexpr unsigned kSize = static_cast<unsigned>(kN);
  T tip[3], cstart[3];
  int distal = 0;
  for (int i = 0; i < 3; ++i) {
    tip[i] = in.beta[i] + tubes[i].length_m;
    cstart[i] = tip[i] - tubes[i].curved_length_m;
    if (value_of(tip[i]) > value_of(tip[distal])) distal = i;
  }
  const T end = tip[distal];
  const double end_v = value_of(end);
  auto clamp = [&](const T& s) -> T {
    if (value_of(s) <= 0.0) return T(0.0);
    if (value_of(s) >= end_v) return end;
    return s;
  };
  T b[7];
  b[0] = T(0.0);
  for (int i = 0; i < 3; ++i) {
    b[1 + i] = clamp(cstart[i]);
    b[4 + i] = clamp(tip[i]);
  }
  for (int i = 1; i < 7; ++i) {  // insertion sort by value (7 elements)
    T key = b[i];
    int j = i - 1;
    while (j >= 0 && value_of(b[j]) > value_of(key)) {
      b[j + 1] = b[j];
      --j;
    }
    b[j + 1] = key;
  }

  T x[kSize];
  for (int i = 0; i < 3; ++i) {
    x[i] = in.alpha[i] - in.beta[i] * in.uz0[i];
    x[3 + i] = in.uz0[i];
  }
  if constexpr (kFrame) {
    for (int k = 6; k < 18; ++k) x[k] = T(0.0);
    x[9] = T(1.0);
    x[13] = T(1.0);
    x[17] = T(1.0);
  }
  T force[3] = {T(0.0), T(0.0), T(0.0)};
  if constexpr (kMoment) {
    x[18] = in.mxy0[0];
    x[19] = in.mxy0[1];
    x[20] = T(0.0);
    for (int i = 0; i < 3; ++i) {
      if (value_of(tip[i]) > 0.0) x[20] += tubes[i].kt * in.uz0[i];
      force[i] = in.force[i];
    }
  }
  if (record != nullptr) {
    for (int k = 0; k < 3; ++k) record[k] = 0.0;
    record += 3;
  }

  T k1[kSize], k2[kSize], k3[kSize], k4[kSize], tmp[kSize];
  const double inv_steps = 1.0 / static_cast<double>(steps);
  for (int seg = 0; seg < 6; ++seg) {
    const double mid = 0.5 * (value_of(b[seg]) + value_of(b[seg + 1]));
    SegmentCoeffs sg{};
    double stiff = 0.0;
    for (int i = 0; i < 3; ++i) {
      sg.present[i] = mid < value_of(tip[i]);
      sg.curved[i] = sg.present[i] && mid >= value_of(cstart[i]) && tubes[i].curvature_per_m != 0.0;
      if (sg.present[i]) stiff += tubes[i].kb;
    }
    sg.inv_k = stiff > 0.0 ? 1.0 / stiff : 0.0;
    for (int i = 0; i < 3; ++i) {
      const double kk = sg.curved[i] ? tubes[i].kb * tubes[i].curvature_per_m : 0.0;
      sg.w[i] = kk * sg.inv_k;
      sg.c[i] = kk / tubes[i].kt;
    }
    const T h = (b[seg + 1] - b[seg]) * inv_steps;
    if (is_exact_zero(h)) {  // e.g. a precurved part that starts behind the plate (clamped to 0)
      if constexpr (kFrame) {
        if (record != nullptr) {
          for (int st = 0; st < steps; ++st, record += 3)
            for (int k = 0; k < 3; ++k) record[k] = value_of(x[6 + k]);
        }
      }
      continue;
    }
    const T half = h * 0.5;
    for (int st = 0; st < steps; ++st) {
      derivative<T, kFrame, kMoment>(sg, x, force, k1);
      for (int k = 0; k < kN; ++k) tmp[k] = x[k] + half * k1[k];
      derivative<T, kFrame, kMoment>(sg, tmp, force, k2);
      for (int k = 0; k < kN; ++k) tmp[k] = x[k] + half * k2[k];
      derivative<T, kFrame, kMoment>(sg, tmp, force, k3);
      for (int k = 0; k < kN; ++k) tmp[k] = x[k] + h * k3[k];
      derivative<T, kFrame, kMoment>(sg, tmp, force, k4);
      const T sixth = h * (1.0 / 6.0);
      for (int k = 0; k < kN; ++k) x[k] += sixth * (k1[k] + 2.0 * (k2[k] + k3[k]) + k4[k]);
      if constexpr (kFrame) {
        if (record != nullptr) {
          for (int k = 0; k < 3; ++k) record[k] = value_of(x[6 + k]);
          record += 3;
        }
      }
    }
  }

  for (int i = 0; i < 3; ++i) out.uz_tip[i] = x[3 + i];
  if constexpr (kFrame) {
    for (int k = 0; k < 3; ++k) out.p[k] = x[6 + k];
    for (int k = 0; k < 9; ++k) out.R[k] = x[9 + k];
  }
  if constexpr (kMoment) {
    const T* cx = x + 9;
    const T* cy = x + 12;
    const T* m = x + 18;
    out.m_tip_xy[0] = cx[0] * m[0] + cx[1] * m[1] + cx[2] * m[2];
    out.m_tip_xy[1] = cy[0] * m[0] + cy[1] * m[1] + cy[2] * m[2];
  } else {
    out.m_tip_xy[0] = T(0.0);
    out.m_tip_xy[1] = T(0.0);
  }
}

}  // namespace ogpoe::ctr::detail
