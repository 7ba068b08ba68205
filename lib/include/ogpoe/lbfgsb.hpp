// L-BFGS-B: limited-memory quasi-Newton minimisation subject to bounds l <= x <= u.
// Byrd, Lu, Nocedal & Zhu (1995), "A limited memory algorithm for bound constrained
// optimization", SIAM J. Sci. Comput. 16(5) (BLNZ95), with the subspace correction of Morales &
// Nocedal (2011), ACM TOMS 38(1) — the algorithm of the reference Fortran code v3.0. See
// docs/lbfgsb.md for the equations and the comparison with SciPy.
//
// Capacity is compile time: the whole workspace (2 N Memory + 12 N doubles and 7 N ints) lives
// inside the object, so minimize() never allocates, throws or calls the OS. Construct once,
// minimise many times. At N = 1073, Memory = 10 the object is 313,888 bytes: place it in static
// storage or in a long-lived owner, not on a small stack.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "ogpoe/lbfgsb/box.hpp"
#include "ogpoe/lbfgsb/cauchy.hpp"
#include "ogpoe/lbfgsb/compact_bfgs.hpp"
#include "ogpoe/lbfgsb/line_search.hpp"
#include "ogpoe/lbfgsb/subspace.hpp"

namespace ogpoe {

/// Stopping rules and limits. Defaults are those of SciPy's L-BFGS-B driver.
struct LbfgsbOptions {
  int max_iterations = 200;   ///< completed iterations (accepted line searches)
  int max_evaluations = 500;  ///< objective calls, never exceeded (counts the initial one)
  double pgtol = 1e-5;        ///< stop when ||proj g||_inf <= pgtol
  double factr = 1e7;         ///< stop when the relative reduction of f <= factr * eps
  int max_linesearch = 20;    ///< objective calls per line search
};

enum class LbfgsbStatus {
  Converged,         ///< projected-gradient or relative-reduction test satisfied
  MaxIterations,     ///< options.max_iterations iterations done
  MaxEvaluations,    ///< a further evaluation would exceed options.max_evaluations
  LineSearchFailed,  ///< no acceptable step even along steepest descent with fresh memory
  NonFinite,         ///< the objective returned NaN/Inf (value or gradient), or x0 is not finite
  InvalidBounds,     ///< lower > upper (or NaN, or an infinite box); nothing was evaluated
};

struct LbfgsbResult {
  LbfgsbStatus status;
  int iterations;
  int evaluations;
  double f;
  double projected_gradient_norm;
};

constexpr const char* to_string(LbfgsbStatus s) noexcept {
  switch (s) {
    case LbfgsbStatus::Converged:
      return "converged";
    case LbfgsbStatus::MaxIterations:
      return "max iterations";
    case LbfgsbStatus::MaxEvaluations:
      return "max evaluations";
    case LbfgsbStatus::LineSearchFailed:
      return "line search failed";
    case LbfgsbStatus::NonFinite:
      return "non-finite objective";
    case LbfgsbStatus::InvalidBounds:
      return "invalid bounds";
  }
  return "unknown";
}

template <int N, int Memory = 10>
class Lbfgsb {
  static_assert(N >= 1, "Lbfgsb needs at least one variable");
  static_assert(Memory >= 1, "Lbfgsb needs at least one correction pair");

 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  /// Minimises objective(x, gradient) -> f over lower <= x <= upper (+-infinity: unbounded;
  /// lower == upper: fixed). x is projected into the box first; on return it holds the best point
  /// found (the last iterate, or a better line-search trial when stopped inside a line search) and
  /// `f` its value. The objective is called as `double f = objective(x, gradient)`.
  template <class Objective>
  LbfgsbResult minimize(Objective& objective, Vector& x, const Vector& lower, const Vector& upper,
                        const LbfgsbOptions& options = {}) noexcept {
    const ObjectiveRef ref{&call_objective<Objective>,
                           const_cast<void*>(static_cast<const void*>(&objective))};
    return minimize(ref, x, lower, upper, options);
  }

  /// The objective as a function pointer and its object: the algorithm is compiled once per N
  /// (lib/src/shapes, extern templates) instead of once per objective type; one indirect call
  /// per evaluation is noise against any objective worth minimising.
  struct ObjectiveRef {
    double (*call)(void* self, const Vector& x, Vector& gradient);
    void* self;
  };
  LbfgsbResult minimize(const ObjectiveRef& objective, Vector& x, const Vector& lower,
                        const Vector& upper, const LbfgsbOptions& options = {}) noexcept;

 private:
  template <class Objective>
  static double call_objective(void* self, const Vector& x, Vector& gradient) {
    return (*static_cast<Objective*>(self))(x, gradient);
  }
  void reset_memory() noexcept;
  void restore_best(Vector& x, bool best_is_trial, double& f, double best_f) noexcept;

  lbfgsb_detail::CompactBfgs<N, Memory> bfgs_;
  lbfgsb_detail::CauchyWork<N, Memory> cauchy_;
  lbfgsb_detail::SubspaceWork<N, Memory> sub_;
  lbfgsb_detail::ReducedMiddle<N, Memory> middle_;
  lbfgsb_detail::MoreThuente line_search_;
  Vector g_;       // gradient at x
  Vector z_;       // Cauchy point, then the subspace minimiser
  Vector d_;       // search direction z - x, then s
  Vector y_;       // gradient change
  Vector x_prev_;  // iterate at the start of the line search
  Vector g_prev_;
  Vector best_x_;  // best line-search trial (for early stops inside a line search)
  Vector best_g_;
  Eigen::Matrix<int, N, 1> nbd_;
  Eigen::Matrix<int, N, 1> where_;
  Eigen::Matrix<int, N, 1> free_index_;  // free variables first, then the active ones
  Eigen::Matrix<int, N, 1> free_mask_;
  bool constrained_ = false;
  bool boxed_ = true;
  bool factor_valid_ = false;
};

// Out of line (not implicitly inline), so that `extern template class Lbfgsb<N>` in
// ogpoe/precompiled.hpp stops every other translation unit from compiling it again.
template <int N, int Memory>
LbfgsbResult Lbfgsb<N, Memory>::minimize(const ObjectiveRef& ref, Vector& x, const Vector& lower,
                                         const Vector& upper,
                                         const LbfgsbOptions& options) noexcept {
  using namespace lbfgsb_detail;
  auto objective = [&ref](const Vector& at, Vector& gradient) {
    return ref.call(ref.self, at, gradient);
  };
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  LbfgsbResult result{LbfgsbStatus::InvalidBounds, 0, 0, kNaN, kNaN};

  // Classify the bounds; reject inconsistent boxes before evaluating anything.
  constrained_ = false;
  boxed_ = true;
  for (int i = 0; i < N; ++i) {
    const double l = lower(i);
    const double u = upper(i);
    if (std::isnan(l) || std::isnan(u) || l > u || l == kInf || u == -kInf) return result;
    const bool lo = l > -kInf;
    const bool up = u < kInf;
    nbd_(i) = lo ? (up ? kBoth : kLowerOnly) : (up ? kUpperOnly : kUnbounded);
    if (nbd_(i) != kBoth) boxed_ = false;
    if (nbd_(i) == kUnbounded) {
      where_(i) = kAlwaysFree;
    } else {
      constrained_ = true;
      where_(i) = (nbd_(i) == kBoth && u - l <= 0.0) ? kFixed : kFree;
    }
    if (lo && x(i) < l) x(i) = l;
    if (up && x(i) > u) x(i) = u;
  }
  if (!x.allFinite()) {
    result.status = LbfgsbStatus::NonFinite;
    return result;
  }
  if (options.max_evaluations < 1) {
    result.status = LbfgsbStatus::MaxEvaluations;
    return result;
  }
  const int max_ls = options.max_linesearch > 0 ? options.max_linesearch : 1;
  const double tol = options.factr * kEps;

  double f = objective(static_cast<const Vector&>(x), g_);
  int nfev = 1;
  result.evaluations = 1;
  result.f = f;
  if (!std::isfinite(f) || !g_.allFinite()) {
    result.status = LbfgsbStatus::NonFinite;
    return result;
  }
  reset_memory();
  free_mask_.setConstant(1);
  int nfree = N;
  for (int i = 0; i < N; ++i) free_index_(i) = i;
  int iter = 0;
  double pg = projected_gradient_norm(x, g_, lower, upper, nbd_);

  auto finish = [&](LbfgsbStatus status, double f_final, double pg_final) {
    result.status = status;
    result.iterations = iter;
    result.evaluations = nfev;
    result.f = f_final;
    result.projected_gradient_norm = pg_final;
    return result;
  };
  if (pg <= options.pgtol) return finish(LbfgsbStatus::Converged, f, pg);
  if (iter >= options.max_iterations) return finish(LbfgsbStatus::MaxIterations, f, pg);

  for (;;) {
    // --- Search direction: Cauchy point, then subspace minimisation (BLNZ95 §4-5). ---
    bool ok = true;
    bool set_changed = false;
    if (!constrained_ && bfgs_.col() > 0) {
      z_ = x;  // unconstrained: skip the Cauchy search, all variables stay free
      cauchy_.c.setZero();
    } else {
      ok = generalized_cauchy_point(x, lower, upper, nbd_, g_, where_, bfgs_, pg, cauchy_, z_);
      if (ok) {
        // Free variables at the Cauchy point (reference freev); K must be refactored when the
        // set changes (or the memory changed since the last factorisation).
        nfree = 0;
        int iact = N;
        for (int i = 0; i < N; ++i) {
          const int is_free = where_(i) <= 0 ? 1 : 0;
          if (is_free != free_mask_(i)) set_changed = true;
          free_mask_(i) = is_free;
          if (is_free)
            free_index_(nfree++) = i;
          else
            free_index_(--iact) = i;
        }
        if (set_changed) factor_valid_ = false;
      }
    }
    if (ok && nfree > 0 && bfgs_.col() > 0) {
      if (!factor_valid_) {
        ok = middle_.factor(bfgs_, free_index_, nfree, free_mask_, sub_);
        factor_valid_ = ok;
      }
      if (ok) {
        if (!constrained_) {
          for (int i = 0; i < N; ++i) sub_.r(i) = -g_(i);
        } else {
          ok = reduced_gradient(bfgs_, x, g_, z_, cauchy_.c, free_index_, nfree, sub_);
        }
      }
      if (ok) ok = subspace_step(bfgs_, x, g_, lower, upper, nbd_, free_index_, nfree, sub_, z_);
    }
    if (!ok) {
      // A singular middle or reduced matrix: restart from steepest descent (reference code).
      if (bfgs_.col() == 0) return finish(LbfgsbStatus::LineSearchFailed, f, pg);
      reset_memory();
      continue;
    }

    // --- Line search along d = z - x, the step limited by the box (docs/lbfgsb.md (15)-(16)).
    // ---
    d_ = z_ - x;
    const double dtd = d_.squaredNorm();
    const double dnorm = std::sqrt(dtd);
    double stpmx = 1e10;
    if (constrained_) {
      if (iter == 0) {
        stpmx = 1.0;
      } else {
        for (int i = 0; i < N; ++i) {
          const double a1 = d_(i);
          if (nbd_(i) == kUnbounded) continue;
          if (a1 < 0.0 && has_lower(nbd_(i))) {
            const double a2 = lower(i) - x(i);
            if (a2 >= 0.0)
              stpmx = 0.0;
            else if (a1 * stpmx < a2)
              stpmx = a2 / a1;
          } else if (a1 > 0.0 && has_upper(nbd_(i))) {
            const double a2 = upper(i) - x(i);
            if (a2 <= 0.0)
              stpmx = 0.0;
            else if (a1 * stpmx > a2)
              stpmx = a2 / a1;
          }
        }
      }
    }
    double stp = (iter == 0 && !boxed_) ? std::fmin(1.0 / dnorm, stpmx) : 1.0;
    x_prev_ = x;
    g_prev_ = g_;
    const double f_old = f;
    double best_f = f;
    bool best_is_trial = false;
    double gd = g_.dot(d_);
    const double gd_old = gd;
    bool failed = !(gd < 0.0);  // not a descent direction: line search impossible
    LineSearchTask task = LineSearchTask::Error;
    if (!failed) {
      task = line_search_.start(f, gd, stp, 1e-3, 0.9, 0.1, 0.0, stpmx);
      int trials = 0;
      while (task == LineSearchTask::Evaluate) {
        if (trials >= max_ls) break;
        if (nfev >= options.max_evaluations) {
          restore_best(x, best_is_trial, f, best_f);
          return finish(LbfgsbStatus::MaxEvaluations, f,
                        projected_gradient_norm(x, g_, lower, upper, nbd_));
        }
        if (stp == 1.0)
          x = z_;
        else
          x = stp * d_ + x_prev_;
        if (constrained_) clamp_into_box(x, lower, upper, nbd_);
        f = objective(static_cast<const Vector&>(x), g_);
        ++nfev;
        ++trials;
        if (!std::isfinite(f) || !g_.allFinite()) {
          restore_best(x, best_is_trial, f, best_f);
          return finish(LbfgsbStatus::NonFinite, f,
                        projected_gradient_norm(x, g_, lower, upper, nbd_));
        }
        if (f < best_f) {
          best_f = f;
          best_is_trial = true;
          best_x_ = x;
          best_g_ = g_;
        }
        gd = g_.dot(d_);
        task = line_search_.next(f, gd, stp);
      }
      failed = (task == LineSearchTask::Evaluate || task == LineSearchTask::Error);
    }
    if (failed) {
      if (bfgs_.col() == 0) {
        restore_best(x, best_is_trial, f, best_f);
        return finish(LbfgsbStatus::LineSearchFailed, f,
                      projected_gradient_norm(x, g_, lower, upper, nbd_));
      }
      // Forget the memory and retry along steepest descent from the last iterate.
      x = x_prev_;
      g_ = g_prev_;
      f = f_old;
      reset_memory();
      continue;
    }

    // --- New iterate: stopping rules (18) of the reference code v3.0. ---
    ++iter;
    pg = projected_gradient_norm(x, g_, lower, upper, nbd_);
    if (pg <= options.pgtol) return finish(LbfgsbStatus::Converged, f, pg);
    if (f_old - f <= tol * std::fmax(std::fmax(std::fabs(f_old), std::fabs(f)), 1.0))
      return finish(LbfgsbStatus::Converged, f, pg);
    if (iter >= options.max_iterations) return finish(LbfgsbStatus::MaxIterations, f, pg);

    // --- BFGS update with s = stp d, y = g - g_old; skipped unless s'y > eps (-g_old's) (17).
    // ---
    y_ = g_ - g_prev_;
    const double yty = y_.squaredNorm();
    double sty;
    double curvature_floor;
    double sts;
    if (stp == 1.0) {
      sty = gd - gd_old;
      curvature_floor = -gd_old;
      sts = dtd;
    } else {
      sty = (gd - gd_old) * stp;
      d_ *= stp;
      curvature_floor = -gd_old * stp;
      sts = stp * stp * dtd;
    }
    if (sty <= kEps * curvature_floor) continue;  // skip: keeps B positive definite
    middle_.pair_added(bfgs_.update(d_, y_, sty, yty, sts));
    factor_valid_ = false;
    if (!bfgs_.form_t()) reset_memory();
  }
}

template <int N, int Memory>
void Lbfgsb<N, Memory>::reset_memory() noexcept {
  bfgs_.reset();
  middle_.reset();
  factor_valid_ = false;
}

template <int N, int Memory>
void Lbfgsb<N, Memory>::restore_best(Vector& x, bool best_is_trial, double& f,
                                     double best_f) noexcept {
  if (best_is_trial) {
    x = best_x_;
    g_ = best_g_;
  } else {
    x = x_prev_;
    g_ = g_prev_;
  }
  f = best_f;
}

}  // namespace ogpoe
