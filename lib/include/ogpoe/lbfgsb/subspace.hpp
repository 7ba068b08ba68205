// Subspace minimisation over the variables free at the Cauchy point (BLNZ95 §5.1, direct primal
// method), with the Morales & Nocedal (2011) correction. Equation numbers: docs/lbfgsb.md.
//
// With Z the n x t selection of the free variables, the reduced model is minimised by
//   d^u = -B_hat^-1 r^c,   B_hat = Z'BZ = theta I - Z'W M W'Z,                            (11)
//   r^c = Z'(g + theta (x^c - x) - W M c),                                                (10)
// and by Sherman-Morrison-Woodbury
//   B_hat^-1 = 1/theta I + 1/theta^2 Z'W K^-1 W'Z,  K = M^-1 - 1/theta W'ZZ'W,            (12)
//   K = [ -D - Y'ZZ'Y/theta   L_a' - R_z'   ]
//       [  L_a - R_z          theta S'AA'S  ]
// where A selects the active variables, L_a is the strict lower triangle of S'AA'Y and R_z the
// upper triangle of S'ZZ'Y. K is factored as U' diag(-I, I) U with U block upper triangular
// (reference routine formk); its blocks are updated incrementally, so an iteration costs
// O(n m + m^3), never an n x n or t x t matrix.
//
// Morales & Nocedal (2011): instead of truncating the step at the first bound (BLNZ95 §5.1),
// project x^c + d^u onto the box; keep the projection if it is a descent direction from x_k,
// otherwise fall back to the truncated step.
#pragma once

#include <Eigen/Core>

#include "ogpoe/lbfgsb/box.hpp"
#include "ogpoe/lbfgsb/compact_bfgs.hpp"
#include "ogpoe/lbfgsb/dense.hpp"
#include "ogpoe/lbfgsb/views.hpp"

namespace ogpoe::lbfgsb_detail {

/// Scratch of the subspace step, over the solver's workspace: wn 2m x 2m, wv and mc of 2 m, r and
/// xp of n entries.
struct SubspaceWork {
  Mat wn;  // U, the factor of K (upper triangle)
  Vec wv;  // W'Z d and K^-1 W'Z d
  Vec mc;  // M c
  Vec r;   // reduced gradient, then the step, free coordinates
  Vec xp;  // Cauchy point backup for the fallback
};

/// The free-set-dependent products inside K, kept up to date incrementally (reference formk):
///   yzy = Y'ZZ'Y,  sas = S'AA'S  (lower triangles, pairs in age order),
///   mix(i, j) = (S'AA'Y)(i, j) for i > j  (L_a),  (S'ZZ'Y)(i, j) for i <= j  (R_z).
/// A new pair costs O(n m); a change of the free set costs O(m^2) per variable that entered or
/// left; so an iteration costs O(n m + m^3) unless the free set changes wholesale, when a full
/// O(n m^2) rebuild is cheaper and is done instead.
class ReducedMiddle {
 public:
  /// Over caller-owned arrays: square 3 m x m (Y'ZZ'Y, S'AA'S, L_a / R_z), ints 2 n.
  ReducedMiddle(int n, int m, double* square, int* ints) noexcept
      : yzy_(square, m, m),
        sas_(square + m * m, m, m),
        mix_(square + 2 * m * m, m, m),
        mask_(ints, n),
        changed_(ints + n, n),
        n_(n),
        m_(m) {}

  /// The memory was emptied.
  void reset() noexcept { valid_ = 0; }
  /// A pair was appended; `dropped_oldest` when the memory was full and the oldest pair left.
  void pair_added(bool dropped_oldest) noexcept {
    if (!dropped_oldest) return;
    // Pair ages shift by one.
    shift_up_left(yzy_, m_);
    shift_up_left(sas_, m_);
    shift_up_left(mix_, m_);
    if (valid_ > 0) --valid_;
  }

  /// Brings the products up to date for the free set index(0 .. nfree-1) (active set
  /// index(nfree .. N-1), membership flags in `free_flag`), then forms and factors K (12)-(13).
  /// False when K is numerically singular.
  bool factor(const CompactBfgs& bfgs, const IntVec& index, int nfree, const IntVec& free_flag,
              SubspaceWork& w) noexcept {
    const int col = bfgs.col();
    // Variables that entered (now free) or left (now active) since the products were formed.
    int nchanged = 0;
    if (valid_ > 0) {
      for (int i = 0; i < n_; ++i)
        if (free_flag(i) != mask_(i)) changed_(nchanged++) = i;
      if (2 * nchanged > n_) valid_ = 0;  // cheaper to rebuild
    }
    if (valid_ > 0 && nchanged > 0) update_old_pairs(bfgs, nchanged);
    for (int p = valid_; p < col; ++p) add_pair(bfgs, p, index, nfree);
    valid_ = col;
    mask_ = free_flag;
    return form_and_factor(bfgs, w);
  }

 private:
  void update_old_pairs(const CompactBfgs& bfgs, int nchanged) noexcept {
    // Raw column pointers in the inner loops: a map's run-time stride costs an address
    // computation per element that a fixed-size matrix did not (same arithmetic, same order).
    const int* changed = changed_.data();
    const int* mask = mask_.data();
    for (int i = 0; i < valid_; ++i) {
      const int pi = bfgs.column(i);
      const double* ws_i = &bfgs.ws()(0, pi);
      const double* wy_i = &bfgs.wy()(0, pi);
      for (int j = 0; j < valid_; ++j) {
        const int pj = bfgs.column(j);
        const double* ws_j = &bfgs.ws()(0, pj);
        const double* wy_j = &bfgs.wy()(0, pj);
        double dyy = 0.0, dss = 0.0, dsy = 0.0;  // (entered - left) contributions
        for (int c = 0; c < nchanged; ++c) {
          const int k = changed[c];
          const double sign = mask[k] ? -1.0 : 1.0;  // was free: left; else entered
          dyy += sign * wy_i[k] * wy_j[k];
          dss += sign * ws_i[k] * ws_j[k];
          dsy += sign * ws_i[k] * wy_j[k];
        }
        if (i >= j) {
          yzy_(i, j) += dyy;  // Z gains the entered variables
          sas_(i, j) -= dss;  // A loses them
        }
        mix_(i, j) += (i <= j) ? dsy : -dsy;
      }
    }
  }

  /// Row and column of pair p over the current free and active sets.
  void add_pair(const CompactBfgs& bfgs, int p, const IntVec& index, int nfree) noexcept {
    const int pp = bfgs.column(p);
    const double* ws_p = &bfgs.ws()(0, pp);
    const double* wy_p = &bfgs.wy()(0, pp);
    const int* idx = index.data();
    for (int j = 0; j < bfgs.col(); ++j) {
      const int pj = bfgs.column(j);
      const double* ws_j = &bfgs.ws()(0, pj);
      const double* wy_j = &bfgs.wy()(0, pj);
      double yy = 0.0, sy_free_pj = 0.0, sy_free_jp = 0.0;
      for (int i = 0; i < nfree; ++i) {
        const int k = idx[i];
        yy += wy_p[k] * wy_j[k];
        sy_free_pj += ws_p[k] * wy_j[k];
        sy_free_jp += ws_j[k] * wy_p[k];
      }
      double ss = 0.0, sy_act_pj = 0.0, sy_act_jp = 0.0;
      for (int i = nfree; i < n_; ++i) {
        const int k = idx[i];
        ss += ws_p[k] * ws_j[k];
        sy_act_pj += ws_p[k] * wy_j[k];
        sy_act_jp += ws_j[k] * wy_p[k];
      }
      yzy_(p, j) = yzy_(j, p) = yy;
      sas_(p, j) = sas_(j, p) = ss;
      mix_(p, j) = (p > j) ? sy_act_pj : sy_free_pj;
      mix_(j, p) = (j > p) ? sy_act_jp : sy_free_jp;
    }
  }

  bool form_and_factor(const CompactBfgs& bfgs, SubspaceWork& w) noexcept {
    const int col = bfgs.col();
    const double theta = bfgs.theta();
    auto& wn = w.wn;
    // Upper triangle of [ D + Y'ZZ'Y/theta   -L_a' + R_z' ]
    //                   [ .                 theta S'AA'S ]
    for (int a = 0; a < col; ++a) {
      for (int b = a; b < col; ++b) {
        wn(a, b) = yzy_(b, a) / theta + (a == b ? bfgs.sy(a, a) : 0.0);
        wn(col + a, col + b) = theta * sas_(b, a);
      }
      for (int b = 0; b < col; ++b) wn(a, col + b) = (b > a) ? -mix_(b, a) : mix_(b, a);
    }
    // U = [ L1'  L1^-1 (-L_a' + R_z') ]  with L1 L1' = D + Y'ZZ'Y/theta and
    //     [ 0    L2'                  ]  L2 L2' = theta S'AA'S + (L1^-1 B)'(L1^-1 B).
    if (!cholesky_upper(wn, 0, col)) return false;
    for (int js = col; js < 2 * col; ++js) {
      for (int i = 0; i < col; ++i) {  // forward substitution with L1 = (upper factor)'
        double s = wn(i, js);
        for (int k = 0; k < i; ++k) s -= wn(k, i) * wn(k, js);
        wn(i, js) = s / wn(i, i);
      }
    }
    for (int is = col; is < 2 * col; ++is) {
      for (int js = is; js < 2 * col; ++js) {
        double s = 0.0;
        for (int k = 0; k < col; ++k) s += wn(k, is) * wn(k, js);
        wn(is, js) += s;
      }
    }
    return cholesky_upper(wn, col, col);
  }

  Mat yzy_, sas_, mix_;
  IntVec mask_;     // free flags the products were formed for
  IntVec changed_;  // variables whose free flag changed
  int n_;
  int m_;
  int valid_ = 0;  // leading pairs whose products are current for mask_
};

/// r = -Z'(g + theta (z - x) - W M c) on the free coordinates ((10) negated). Reference cmprlb.
[[gnu::noinline]] inline bool reduced_gradient(const CompactBfgs& bfgs, const Vec& x, const Vec& g,
                                               const Vec& z, const Vec& c, const IntVec& index,
                                               int nfree, SubspaceWork& w) noexcept {
  const int col = bfgs.col();
  const double theta = bfgs.theta();
  for (int i = 0; i < nfree; ++i) {
    const int k = index(i);
    w.r(i) = -theta * (z(k) - x(k)) - g(k);
  }
  if (!bfgs.times_middle(c, w.mc)) return false;
  const int* idx = index.data();
  double* __restrict r = w.r.data();  // no alias of S or Y: lets GCC vectorise the loops
  for (int j = 0; j < col; ++j) {
    const int pj = bfgs.column(j);
    const double* __restrict wy_j = &bfgs.wy()(0, pj);
    const double* __restrict ws_j = &bfgs.ws()(0, pj);
    const double a1 = w.mc(j);
    const double a2 = theta * w.mc(col + j);
    for (int i = 0; i < nfree; ++i) {
      const int k = idx[i];
      r[i] += wy_j[k] * a1 + ws_j[k] * a2;
    }
  }
  return true;
}

/// Minimises the model over the free variables starting from the Cauchy point z (modified in
/// place). w.r holds the reduced gradient from reduced_gradient(). Reference subsm (v3.0).
[[gnu::noinline]] inline bool subspace_step(const CompactBfgs& bfgs, const Vec& x, const Vec& g,
                                            const ConstVec& lower, const ConstVec& upper,
                                            const IntVec& nbd, const IntVec& index, int nfree,
                                            SubspaceWork& w, Vec& z) noexcept {
  const int col = bfgs.col();
  const double theta = bfgs.theta();
  auto& d = w.r;
  const int* idx = index.data();
  double* __restrict dp = d.data();
  // wv = W'Z r.
  for (int j = 0; j < col; ++j) {
    const int pj = bfgs.column(j);
    const double* __restrict wy_j = &bfgs.wy()(0, pj);
    const double* __restrict ws_j = &bfgs.ws()(0, pj);
    double t1 = 0.0;
    double t2 = 0.0;
    for (int i = 0; i < nfree; ++i) {
      const int k = idx[i];
      t1 += wy_j[k] * dp[i];
      t2 += ws_j[k] * dp[i];
    }
    w.wv(j) = t1;
    w.wv(col + j) = theta * t2;
  }
  // wv = K^-1 wv with K = U' diag(-I, I) U.
  if (!solve_upper_transposed(w.wn, 0, 2 * col, w.wv, 0)) return false;
  for (int j = 0; j < col; ++j) w.wv(j) = -w.wv(j);
  if (!solve_upper(w.wn, 0, 2 * col, w.wv, 0)) return false;
  // d = (1/theta) r + (1/theta^2) Z'W wv  ((12) applied to r).
  for (int j = 0; j < col; ++j) {
    const int pj = bfgs.column(j);
    const double* __restrict wy_j = &bfgs.wy()(0, pj);
    const double* __restrict ws_j = &bfgs.ws()(0, pj);
    const double a1 = w.wv(j) / theta;
    const double a2 = w.wv(col + j);
    for (int i = 0; i < nfree; ++i) {
      const int k = idx[i];
      dp[i] += wy_j[k] * a1 + ws_j[k] * a2;
    }
  }
  d.head(nfree) *= 1.0 / theta;

  // Morales-Nocedal: project z + d onto the box.
  w.xp = z;
  bool projected = false;
  for (int i = 0; i < nfree; ++i) {
    const int k = index(i);
    const double xk = z(k) + d(i);
    switch (nbd(k)) {
      case kLowerOnly:
        z(k) = std::fmax(lower(k), xk);
        projected = projected || z(k) == lower(k);
        break;
      case kBoth:
        z(k) = std::fmin(upper(k), std::fmax(lower(k), xk));
        projected = projected || z(k) == lower(k) || z(k) == upper(k);
        break;
      case kUpperOnly:
        z(k) = std::fmin(upper(k), xk);
        projected = projected || z(k) == upper(k);
        break;
      default:
        z(k) = xk;
        break;
    }
  }
  if (!projected) return true;
  // Keep the projected point only if it is a descent direction from x_k.
  double dd = 0.0;
  for (int i = 0; i < x.size(); ++i) dd += (z(i) - x(i)) * g(i);
  if (dd <= 0.0) return true;
  // Otherwise: the truncated step z + alpha d, alpha = max{a <= 1 : feasible} (14).
  z = w.xp;
  double alpha = 1.0;
  double temp1 = alpha;
  int ibd = -1;
  for (int i = 0; i < nfree; ++i) {
    const int k = index(i);
    const double dk = d(i);
    if (nbd(k) == kUnbounded) continue;
    if (dk < 0.0 && has_lower(nbd(k))) {
      const double temp2 = lower(k) - z(k);
      if (temp2 >= 0.0)
        temp1 = 0.0;
      else if (dk * alpha < temp2)
        temp1 = temp2 / dk;
    } else if (dk > 0.0 && has_upper(nbd(k))) {
      const double temp2 = upper(k) - z(k);
      if (temp2 <= 0.0)
        temp1 = 0.0;
      else if (dk * alpha > temp2)
        temp1 = temp2 / dk;
    }
    if (temp1 < alpha) {
      alpha = temp1;
      ibd = i;
    }
  }
  if (alpha < 1.0 && ibd >= 0) {
    // Put the blocking variable exactly on its bound.
    const int k = index(ibd);
    if (d(ibd) > 0.0) {
      z(k) = upper(k);
      d(ibd) = 0.0;
    } else if (d(ibd) < 0.0) {
      z(k) = lower(k);
      d(ibd) = 0.0;
    }
  }
  for (int i = 0; i < nfree; ++i) z(index(i)) += alpha * d(i);
  return true;
}

}  // namespace ogpoe::lbfgsb_detail
