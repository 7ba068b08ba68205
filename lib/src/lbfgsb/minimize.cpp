// The L-BFGS-B algorithm (ogpoe/lbfgsb.hpp; docs/lbfgsb.md), compiled once for run-time n and m
// over the caller's workspace (ogpoe/lbfgsb/workspace.hpp). Every array is an Eigen map: nothing
// here allocates, throws or calls the OS (the no-heap symbol check covers this archive).
#include <cmath>
#include <limits>

#include "ogpoe/lbfgsb/box.hpp"
#include "ogpoe/lbfgsb/cauchy.hpp"
#include "ogpoe/lbfgsb/compact_bfgs.hpp"
#include "ogpoe/lbfgsb/line_search.hpp"
#include "ogpoe/lbfgsb/subspace.hpp"
#include "ogpoe/lbfgsb/workspace.hpp"

namespace ogpoe::lbfgsb_detail {
namespace {

/// One minimisation: the views of the workspace and the state of the iteration.
class Solver {
 public:
  Solver(const Workspace& w, double* x, double* g) noexcept
      : Solver(w, x, g, w.vectors, vector_stride(w.n), w.small, small_stride(w.m)) {}

  LbfgsbResult run(Evaluate evaluate, void* context, const ConstVec& lower, const ConstVec& upper,
                   const LbfgsbOptions& options) noexcept;

 private:
  // v: the n-vectors at stride lv; s: the 2m-vectors at stride ls (workspace.hpp).
  Solver(const Workspace& w, double* x, double* g, double* v, long lv, double* s, long ls) noexcept
      : n_(w.n),
        bfgs_(w.n, w.m, w.ws, w.wy, w.square),
        cauchy_{Vec(v, w.n),
                Vec(v + lv, w.n),
                IntVec(w.ints, w.n),
                Vec(s, 2 * w.m),
                Vec(s + ls, 2 * w.m),
                Vec(s + 2 * ls, 2 * w.m),
                Vec(s + 3 * ls, 2 * w.m)},
        sub_{Mat(w.wn, 2 * w.m, 2 * w.m), Vec(s + 4 * ls, 2 * w.m), Vec(s + 5 * ls, 2 * w.m),
             Vec(v + 2 * lv, w.n), Vec(v + 3 * lv, w.n)},
        middle_(w.n, w.m, w.square + 3 * w.m * w.m, w.ints + w.n),
        x_(x, w.n),
        g_(g, w.n),
        z_(v + 4 * lv, w.n),
        d_(v + 5 * lv, w.n),
        y_(v + 6 * lv, w.n),
        x_prev_(v + 7 * lv, w.n),
        g_prev_(v + 8 * lv, w.n),
        best_x_(v + 9 * lv, w.n),
        best_g_(v + 10 * lv, w.n),
        nbd_(w.ints + 3 * w.n, w.n),
        where_(w.ints + 4 * w.n, w.n),
        free_index_(w.ints + 5 * w.n, w.n),
        free_mask_(w.ints + 6 * w.n, w.n) {}

  void reset_memory() noexcept {
    bfgs_.reset();
    middle_.reset();
    factor_valid_ = false;
  }
  void restore_best(Vec& x, bool best_is_trial, double& f, double best_f) noexcept {
    if (best_is_trial) {
      x = best_x_;
      g_ = best_g_;
    } else {
      x = x_prev_;
      g_ = g_prev_;
    }
    f = best_f;
  }

  int n_;
  CompactBfgs bfgs_;
  CauchyWork cauchy_;
  SubspaceWork sub_;
  ReducedMiddle middle_;
  MoreThuente line_search_;
  Vec x_;       // the caller's iterate
  Vec g_;       // gradient at x (the caller's array, written by the objective)
  Vec z_;       // Cauchy point, then the subspace minimiser
  Vec d_;       // search direction z - x, then s
  Vec y_;       // gradient change
  Vec x_prev_;  // iterate at the start of the line search
  Vec g_prev_;
  Vec best_x_;  // best line-search trial (for early stops inside a line search)
  Vec best_g_;
  IntVec nbd_;
  IntVec where_;
  IntVec free_index_;  // free variables first, then the active ones
  IntVec free_mask_;
  bool constrained_ = false;
  bool boxed_ = true;
  bool factor_valid_ = false;
};

LbfgsbResult Solver::run(Evaluate evaluate, void* context, const ConstVec& lower,
                         const ConstVec& upper, const LbfgsbOptions& options) noexcept {
  Vec& x = x_;
  const int n = n_;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  LbfgsbResult result{LbfgsbStatus::InvalidBounds, 0, 0, kNaN, kNaN};

  // Classify the bounds; reject inconsistent boxes before evaluating anything.
  constrained_ = false;
  boxed_ = true;
  for (int i = 0; i < n; ++i) {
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

  double f = evaluate(context);
  int nfev = 1;
  result.evaluations = 1;
  result.f = f;
  if (!std::isfinite(f) || !g_.allFinite()) {
    result.status = LbfgsbStatus::NonFinite;
    return result;
  }
  reset_memory();
  free_mask_.setConstant(1);
  int nfree = n;
  for (int i = 0; i < n; ++i) free_index_(i) = i;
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
        int iact = n;
        for (int i = 0; i < n; ++i) {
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
          for (int i = 0; i < n; ++i) sub_.r(i) = -g_(i);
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
        for (int i = 0; i < n; ++i) {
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
        f = evaluate(context);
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

}  // namespace

LbfgsbResult minimize(const Workspace& workspace, Evaluate evaluate, void* context, double* x,
                      double* g, const double* lower, const double* upper,
                      const LbfgsbOptions& options) noexcept {
  const Workspace& w = workspace;
  if (w.n < 1 || w.m < 1 || !w.ws || !w.wy || !w.square || !w.wn || !w.small || !w.vectors ||
      !w.ints || !evaluate || !x || !g || !lower || !upper) {
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    return LbfgsbResult{LbfgsbStatus::InvalidBounds, 0, 0, kNaN, kNaN};
  }
  Solver solver(w, x, g);
  return solver.run(evaluate, context, ConstVec(lower, w.n), ConstVec(upper, w.n), options);
}

}  // namespace ogpoe::lbfgsb_detail
