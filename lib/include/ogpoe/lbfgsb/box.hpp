// Box constraints for L-BFGS-B: bound classification, projection and the projected gradient.
// The encoding follows the reference code (Zhu, Byrd, Lu & Nocedal 1997, v3.0 by Morales & Nocedal
// 2011) so that the algorithm reads like the paper: nbd = 0 unbounded, 1 lower only, 2 both,
// 3 upper only.
#pragma once

#include <cmath>

#include "ogpoe/lbfgsb/views.hpp"

namespace ogpoe::lbfgsb_detail {

enum BoundKind : int { kUnbounded = 0, kLowerOnly = 1, kBoth = 2, kUpperOnly = 3 };

constexpr bool has_lower(int nbd) noexcept {
  return nbd == kLowerOnly || nbd == kBoth;
}
constexpr bool has_upper(int nbd) noexcept {
  return nbd == kBoth || nbd == kUpperOnly;
}

/// State of a variable at the generalized Cauchy point (the reference code's `iwhere`).
enum VarState : int {
  kFreeNoGradient = -3,  ///< free, bounded, with a zero gradient component
  kAlwaysFree = -1,      ///< no bound at all
  kFree = 0,             ///< free and bounded
  kAtLower = 1,          ///< active at its lower bound
  kAtUpper = 2,          ///< active at its upper bound
  kFixed = 3,            ///< lower == upper: never moves
};

/// ||P(x - g) - x||_inf, the stationarity measure of the bound-constrained problem (docs/lbfgsb.md
/// (18)).
inline double projected_gradient_norm(const Vec& x, const Vec& g, const ConstVec& lower,
                                      const ConstVec& upper, const IntVec& nbd) noexcept {
  double norm = 0.0;
  for (int i = 0; i < x.size(); ++i) {
    double gi = g(i);
    if (gi < 0.0) {
      if (has_upper(nbd(i))) gi = std::fmax(x(i) - upper(i), gi);
    } else {
      if (has_lower(nbd(i))) gi = std::fmin(x(i) - lower(i), gi);
    }
    norm = std::fmax(norm, std::fabs(gi));
  }
  return norm;
}

/// Clamps x into the box in place. The reference code never projects a trial point because in
/// exact arithmetic x + stp d stays feasible for stp <= stpmax; with rounding (and fused
/// multiply-add, which aarch64 compilers contract by default) it can land one ulp outside.
inline void clamp_into_box(Vec& x, const ConstVec& lower, const ConstVec& upper,
                           const IntVec& nbd) noexcept {
  for (int i = 0; i < x.size(); ++i) {
    if (has_lower(nbd(i)) && x(i) < lower(i)) x(i) = lower(i);
    if (has_upper(nbd(i)) && x(i) > upper(i)) x(i) = upper(i);
  }
}

}  // namespace ogpoe::lbfgsb_detail
