// Moré–Thuente line search (Moré & Thuente 1994, "Line search algorithms with guaranteed
// sufficient decrease"; MINPACK-2 dcsrch/dcstep), as used by L-BFGS-B. It finds a step satisfying
// the strong Wolfe conditions
//   phi(stp) <= phi(0) + ftol stp phi'(0)          (sufficient decrease)
//   |phi'(stp)| <= gtol |phi'(0)|                  (curvature)
// by safeguarded cubic/quadratic interpolation inside an interval of uncertainty that shrinks
// geometrically. Reverse communication: the caller evaluates phi at the requested step.
#pragma once

#include <cmath>

namespace ogpoe::lbfgsb_detail {

enum class LineSearchTask {
  Evaluate,   ///< evaluate phi and phi' at the returned step, then call next()
  Converged,  ///< the strong Wolfe conditions hold at the last evaluated step
  Warning,    ///< no further progress possible (rounding, xtol, stpmax or stpmin reached)
  Error,      ///< invalid input (step outside [stpmin, stpmax], ascent direction, ...)
};

class MoreThuente {
 public:
  /// Starts a search from phi(0) = f, phi'(0) = g < 0 with trial step `stp`.
  LineSearchTask start(double f, double g, double& stp, double ftol, double gtol, double xtol,
                       double stpmin, double stpmax) noexcept {
    if (!(stp >= stpmin) || !(stp <= stpmax) || !(g < 0.0) || ftol < 0.0 || gtol < 0.0 ||
        xtol < 0.0 || stpmin < 0.0 || stpmax < stpmin)
      return LineSearchTask::Error;
    ftol_ = ftol;
    gtol_ = gtol;
    xtol_ = xtol;
    stpmin_ = stpmin;
    stpmax_ = stpmax;
    brackt_ = false;
    stage_ = 1;
    finit_ = f;
    ginit_ = g;
    gtest_ = ftol * ginit_;
    width_ = stpmax - stpmin;
    width1_ = width_ / 0.5;
    stx_ = 0.0;
    fx_ = finit_;
    gx_ = ginit_;
    sty_ = 0.0;
    fy_ = finit_;
    gy_ = ginit_;
    stmin_ = 0.0;
    stmax_ = stp + kExtrapUpper * stp;
    return LineSearchTask::Evaluate;
  }

  /// Continues with phi(stp) = f, phi'(stp) = g at the step returned previously.
  LineSearchTask next(double f, double g, double& stp) noexcept {
    const double ftest = finit_ + stp * gtest_;
    if (stage_ == 1 && f <= ftest && g >= 0.0) stage_ = 2;
    // Warnings first, as in dcsrch, then convergence (which takes precedence).
    LineSearchTask task = LineSearchTask::Evaluate;
    if (brackt_ && (stp <= stmin_ || stp >= stmax_)) task = LineSearchTask::Warning;
    if (brackt_ && stmax_ - stmin_ <= xtol_ * stmax_) task = LineSearchTask::Warning;
    if (stp == stpmax_ && f <= ftest && g <= gtest_) task = LineSearchTask::Warning;
    if (stp == stpmin_ && (f > ftest || g >= gtest_)) task = LineSearchTask::Warning;
    if (f <= ftest && std::fabs(g) <= gtol_ * (-ginit_)) task = LineSearchTask::Converged;
    if (task != LineSearchTask::Evaluate) return task;

    // In the first stage use the modified function psi(stp) = phi(stp) - stp gtest, whose
    // minimiser satisfies sufficient decrease (Moré & Thuente §3).
    if (stage_ == 1 && f <= fx_ && f > ftest) {
      const double fm = f - stp * gtest_;
      double fxm = fx_ - stx_ * gtest_;
      double fym = fy_ - sty_ * gtest_;
      const double gm = g - gtest_;
      double gxm = gx_ - gtest_;
      double gym = gy_ - gtest_;
      step(stx_, fxm, gxm, sty_, fym, gym, stp, fm, gm, brackt_, stmin_, stmax_);
      fx_ = fxm + stx_ * gtest_;
      fy_ = fym + sty_ * gtest_;
      gx_ = gxm + gtest_;
      gy_ = gym + gtest_;
    } else {
      step(stx_, fx_, gx_, sty_, fy_, gy_, stp, f, g, brackt_, stmin_, stmax_);
    }
    // Bisect when the interval did not shrink enough over two steps.
    if (brackt_) {
      if (std::fabs(sty_ - stx_) >= 0.66 * width1_) stp = stx_ + 0.5 * (sty_ - stx_);
      width1_ = width_;
      width_ = std::fabs(sty_ - stx_);
    }
    if (brackt_) {
      stmin_ = std::fmin(stx_, sty_);
      stmax_ = std::fmax(stx_, sty_);
    } else {
      stmin_ = stp + kExtrapLower * (stp - stx_);
      stmax_ = stp + kExtrapUpper * (stp - stx_);
    }
    stp = std::fmax(stp, stpmin_);
    stp = std::fmin(stp, stpmax_);
    // No further progress possible: fall back to the best step so far.
    if ((brackt_ && (stp <= stmin_ || stp >= stmax_)) ||
        (brackt_ && stmax_ - stmin_ <= xtol_ * stmax_))
      stp = stx_;
    return LineSearchTask::Evaluate;
  }

 private:
  static constexpr double kExtrapLower = 1.1;
  static constexpr double kExtrapUpper = 4.0;

  /// One safeguarded step (dcstep): updates the interval [stx, sty] and computes the next trial
  /// from the cubic and quadratic (secant) interpolants, Moré & Thuente §4 cases 1-4.
  static void step(double& stx, double& fx, double& dx, double& sty, double& fy, double& dy,
                   double& stp, double fp, double dp, bool& brackt, double stpmin,
                   double stpmax) noexcept {
    const double sgnd = dp * (dx / std::fabs(dx));
    double stpf;
    if (fp > fx) {
      // Case 1: higher function value; the minimum is bracketed.
      const double theta = 3.0 * (fx - fp) / (stp - stx) + dx + dp;
      const double s = std::fmax(std::fabs(theta), std::fmax(std::fabs(dx), std::fabs(dp)));
      double gamma = s * std::sqrt((theta / s) * (theta / s) - (dx / s) * (dp / s));
      if (stp < stx) gamma = -gamma;
      const double p = (gamma - dx) + theta;
      const double q = ((gamma - dx) + gamma) + dp;
      const double r = p / q;
      const double stpc = stx + r * (stp - stx);
      const double stpq = stx + ((dx / ((fx - fp) / (stp - stx) + dx)) / 2.0) * (stp - stx);
      if (std::fabs(stpc - stx) < std::fabs(stpq - stx))
        stpf = stpc;
      else
        stpf = stpc + (stpq - stpc) / 2.0;
      brackt = true;
    } else if (sgnd < 0.0) {
      // Case 2: lower value, derivatives of opposite sign; the minimum is bracketed.
      const double theta = 3.0 * (fx - fp) / (stp - stx) + dx + dp;
      const double s = std::fmax(std::fabs(theta), std::fmax(std::fabs(dx), std::fabs(dp)));
      double gamma = s * std::sqrt((theta / s) * (theta / s) - (dx / s) * (dp / s));
      if (stp > stx) gamma = -gamma;
      const double p = (gamma - dp) + theta;
      const double q = ((gamma - dp) + gamma) + dx;
      const double r = p / q;
      const double stpc = stp + r * (stx - stp);
      const double stpq = stp + (dp / (dp - dx)) * (stx - stp);
      stpf = (std::fabs(stpc - stp) > std::fabs(stpq - stp)) ? stpc : stpq;
      brackt = true;
    } else if (std::fabs(dp) < std::fabs(dx)) {
      // Case 3: lower value, same sign, the derivative magnitude decreases.
      const double theta = 3.0 * (fx - fp) / (stp - stx) + dx + dp;
      const double s = std::fmax(std::fabs(theta), std::fmax(std::fabs(dx), std::fabs(dp)));
      double gamma = s * std::sqrt(std::fmax(0.0, (theta / s) * (theta / s) - (dx / s) * (dp / s)));
      if (stp > stx) gamma = -gamma;
      const double p = (gamma - dp) + theta;
      const double q = (gamma + (dx - dp)) + gamma;
      const double r = p / q;
      double stpc;
      if (r < 0.0 && gamma != 0.0)
        stpc = stp + r * (stx - stp);
      else if (stp > stx)
        stpc = stpmax;
      else
        stpc = stpmin;
      const double stpq = stp + (dp / (dp - dx)) * (stx - stp);
      if (brackt) {
        stpf = (std::fabs(stpc - stp) < std::fabs(stpq - stp)) ? stpc : stpq;
        if (stp > stx)
          stpf = std::fmin(stp + 0.66 * (sty - stp), stpf);
        else
          stpf = std::fmax(stp + 0.66 * (sty - stp), stpf);
      } else {
        stpf = (std::fabs(stpc - stp) > std::fabs(stpq - stp)) ? stpc : stpq;
        stpf = std::fmin(stpmax, stpf);
        stpf = std::fmax(stpmin, stpf);
      }
    } else {
      // Case 4: lower value, same sign, the derivative does not decrease.
      if (brackt) {
        const double theta = 3.0 * (fp - fy) / (sty - stp) + dy + dp;
        const double s = std::fmax(std::fabs(theta), std::fmax(std::fabs(dy), std::fabs(dp)));
        double gamma = s * std::sqrt((theta / s) * (theta / s) - (dy / s) * (dp / s));
        if (stp > sty) gamma = -gamma;
        const double p = (gamma - dp) + theta;
        const double q = ((gamma - dp) + gamma) + dy;
        const double r = p / q;
        stpf = stp + r * (sty - stp);
      } else if (stp > stx) {
        stpf = stpmax;
      } else {
        stpf = stpmin;
      }
    }
    // Update the interval of uncertainty.
    if (fp > fx) {
      sty = stp;
      fy = fp;
      dy = dp;
    } else {
      if (sgnd < 0.0) {
        sty = stx;
        fy = fx;
        dy = dx;
      }
      stx = stp;
      fx = fp;
      dx = dp;
    }
    stp = stpf;
  }

  double ftol_ = 1e-3, gtol_ = 0.9, xtol_ = 0.1, stpmin_ = 0.0, stpmax_ = 0.0;
  bool brackt_ = false;
  int stage_ = 1;
  double finit_ = 0.0, ginit_ = 0.0, gtest_ = 0.0, width_ = 0.0, width1_ = 0.0;
  double stx_ = 0.0, fx_ = 0.0, gx_ = 0.0, sty_ = 0.0, fy_ = 0.0, gy_ = 0.0;
  double stmin_ = 0.0, stmax_ = 0.0;
};

}  // namespace ogpoe::lbfgsb_detail
