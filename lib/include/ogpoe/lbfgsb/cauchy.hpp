// Generalized Cauchy point (BLNZ95 §4; equation numbers are those of docs/lbfgsb.md): the first
// local minimiser of the quadratic model
//   m(x) = f + g'(x - x_k) + 1/2 (x - x_k)' B (x - x_k)                                  (2)
// along the projected steepest-descent path x(t) = P(x_k - t g, l, u)                     (7)
// The path is piecewise linear; its breakpoints t_i (7) are visited in increasing order with an
// in-place binary heap over a fixed index array (no sorting, no allocation: only the breakpoints
// actually passed are popped). On each segment the model is the 1-D quadratic
//   f'(dt) = f1 + dt f2,   minimiser dt* = -f1 / f2 (8)
// and f1, f2 are updated in O(m) per breakpoint through c = W'(x(t) - x_k) and p = W'd
// (9).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "ogpoe/lbfgsb/box.hpp"
#include "ogpoe/lbfgsb/compact_bfgs.hpp"

namespace ogpoe::lbfgsb_detail {

/// Pops the least breakpoint of the heap t[0..n-1] into t[n-1] (with its variable in order[n-1])
/// and restores the heap property on t[0..n-2]. `build` first heapifies t[0..n-1]. Reference
/// hpsolb.
template <class TV, class IV>
void heap_pop_least(int n, TV& t, IV& order, bool build) noexcept {
  if (build) {
    for (int k = 1; k < n; ++k) {
      const double key = t(k);
      const int item = order(k);
      int i = k;
      while (i > 0) {
        const int parent = (i - 1) / 2;
        if (!(key < t(parent))) break;
        t(i) = t(parent);
        order(i) = order(parent);
        i = parent;
      }
      t(i) = key;
      order(i) = item;
    }
  }
  if (n > 1) {
    const double out = t(0);
    const int out_item = order(0);
    const double key = t(n - 1);
    const int item = order(n - 1);
    int i = 0;
    for (;;) {
      int j = 2 * i + 1;
      if (j > n - 2) break;
      if (j + 1 <= n - 2 && t(j + 1) < t(j)) ++j;
      if (!(t(j) < key)) break;
      t(i) = t(j);
      order(i) = order(j);
      i = j;
    }
    t(i) = key;
    order(i) = item;
    t(n - 1) = out;
    order(n - 1) = out_item;
  }
}

/// Scratch of the Cauchy search, over the solver's workspace: d, t of n entries, order n ints,
/// p, c, wbp, v of 2 m.
struct CauchyWork {
  Vec d;         // projected steepest-descent direction on the current segment
  Vec t;         // breakpoints (heap)
  IntVec order;  // variable index of each breakpoint
  Vec p;         // W'd                                                                (8)
  Vec c;         // W'(x^c - x_k), output used by the subspace step
  Vec wbp;       // row b of W
  Vec v;         // M times a 2m vector
};

/// Computes the generalized Cauchy point xcp from x (feasible) and its gradient g; updates the
/// variable states `where`. False only when a product with M fails (singular factor).
[[gnu::noinline]] inline bool generalized_cauchy_point(const Vec& x, const ConstVec& lower,
                                                       const ConstVec& upper, const IntVec& nbd,
                                                       const Vec& g, IntVec& where,
                                                       const CompactBfgs& bfgs, double pg_norm,
                                                       CauchyWork& w, Vec& xcp) noexcept {
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  const int n = static_cast<int>(x.size());
  const int col = bfgs.col();
  const double theta = bfgs.theta();
  w.c.setZero();
  if (pg_norm <= 0.0) {  // x is already stationary: the Cauchy point is x itself
    xcp = x;
    return true;
  }
  bool bounded = true;  // every free coordinate of d hits a bound eventually
  int nbreak = 0;
  int free_no_break = 0;
  int ibkmin = 0;
  double bkmin = 0.0;
  double f1 = 0.0;  // f'(0) = -d'd along d = -g on the free coordinates
  for (int i = 0; i < n; ++i) {
    const double neggi = -g(i);
    if (where(i) != kFixed && where(i) != kAlwaysFree) {
      const double tl = has_lower(nbd(i)) ? x(i) - lower(i) : 0.0;
      const double tu = has_upper(nbd(i)) ? upper(i) - x(i) : 0.0;
      const bool at_lower = has_lower(nbd(i)) && tl <= 0.0;
      const bool at_upper = has_upper(nbd(i)) && tu <= 0.0;
      where(i) = kFree;
      if (at_lower) {
        if (neggi <= 0.0) where(i) = kAtLower;
      } else if (at_upper) {
        if (neggi >= 0.0) where(i) = kAtUpper;
      } else if (std::fabs(neggi) <= 0.0) {
        where(i) = kFreeNoGradient;
      }
    }
    if (where(i) != kFree && where(i) != kAlwaysFree) {
      w.d(i) = 0.0;
      continue;
    }
    w.d(i) = neggi;
    f1 -= neggi * neggi;
    if (has_lower(nbd(i)) && neggi < 0.0) {  // breakpoint (7) at the lower bound
      w.order(nbreak) = i;
      w.t(nbreak) = (x(i) - lower(i)) / (-neggi);
      if (nbreak == 0 || w.t(nbreak) < bkmin) {
        bkmin = w.t(nbreak);
        ibkmin = nbreak;
      }
      ++nbreak;
    } else if (has_upper(nbd(i)) && neggi > 0.0) {  // breakpoint at the upper bound
      w.order(nbreak) = i;
      w.t(nbreak) = (upper(i) - x(i)) / neggi;
      if (nbreak == 0 || w.t(nbreak) < bkmin) {
        bkmin = w.t(nbreak);
        ibkmin = nbreak;
      }
      ++nbreak;
    } else {
      ++free_no_break;
      if (std::fabs(neggi) > 0.0) bounded = false;
    }
  }
  xcp = x;
  if (nbreak == 0 && free_no_break == 0) return true;  // d = 0: x is the Cauchy point

  // p = W'd (8), with W = [Y, theta S].
  for (int j = 0; j < col; ++j) {
    const int cj = bfgs.column(j);
    w.p(j) = bfgs.wy().col(cj).dot(w.d);
    w.p(col + j) = theta * bfgs.ws().col(cj).dot(w.d);
  }
  double f2 = -theta * f1;  // f''(0) = theta d'd - p'Mp                                  (8)
  const double f2_org = f2;
  if (col > 0) {
    if (!bfgs.times_middle(w.p, w.v)) return false;
    f2 -= w.v.head(2 * col).dot(w.p.head(2 * col));
  }
  double dtm = -f1 / f2;
  double tsum = 0.0;
  bool all_hit = false;
  if (nbreak > 0) {
    int nleft = nbreak;
    int iter = 1;
    double tj = 0.0;
    for (;;) {
      const double tj0 = tj;
      int ibp;
      if (iter == 1) {
        tj = bkmin;
        ibp = w.order(ibkmin);
      } else {
        if (iter == 2 && ibkmin != nbreak - 1) {
          // The least breakpoint was used without the heap: replace it by the last one.
          w.t(ibkmin) = w.t(nbreak - 1);
          w.order(ibkmin) = w.order(nbreak - 1);
        }
        heap_pop_least(nleft, w.t, w.order, iter == 2);
        tj = w.t(nleft - 1);
        ibp = w.order(nleft - 1);
      }
      const double dt = tj - tj0;
      if (dtm < dt) break;  // the minimiser lies inside the current segment
      // Fix variable ibp at its bound and move to the next segment.
      tsum += dt;
      --nleft;
      ++iter;
      const double dibp = w.d(ibp);
      w.d(ibp) = 0.0;
      double zibp;
      if (dibp > 0.0) {
        zibp = upper(ibp) - x(ibp);
        xcp(ibp) = upper(ibp);
        where(ibp) = kAtUpper;
      } else {
        zibp = lower(ibp) - x(ibp);
        xcp(ibp) = lower(ibp);
        where(ibp) = kAtLower;
      }
      if (nleft == 0 && nbreak == n) {  // every variable is at a bound
        dtm = dt;
        all_hit = true;
        break;
      }
      const double dibp2 = dibp * dibp;
      // Segment update of f' and f'' (9).
      f1 = f1 + dt * f2 + dibp2 - theta * dibp * zibp;
      f2 = f2 - theta * dibp2;
      if (col > 0) {
        w.c.head(2 * col) += dt * w.p.head(2 * col);
        for (int j = 0; j < col; ++j) {
          const int cj = bfgs.column(j);
          w.wbp(j) = bfgs.wy()(ibp, cj);
          w.wbp(col + j) = theta * bfgs.ws()(ibp, cj);
        }
        if (!bfgs.times_middle(w.wbp, w.v)) return false;
        const double wmc = w.c.head(2 * col).dot(w.v.head(2 * col));
        const double wmp = w.p.head(2 * col).dot(w.v.head(2 * col));
        const double wmw = w.wbp.head(2 * col).dot(w.v.head(2 * col));
        w.p.head(2 * col) -= dibp * w.wbp.head(2 * col);
        f1 += dibp * wmc;
        f2 += 2.0 * dibp * wmp - dibp2 * wmw;
      }
      // Guard against a loss of positive curvature by cancellation (reference v3.0).
      f2 = std::fmax(kEps * f2_org, f2);
      if (nleft > 0) {
        dtm = -f1 / f2;
        continue;
      }
      dtm = bounded ? 0.0 : -f1 / f2;
      break;
    }
  }
  if (!all_hit) {
    if (dtm <= 0.0) dtm = 0.0;
    tsum += dtm;
    xcp += tsum * w.d;
  }
  if (col > 0) w.c.head(2 * col) += dtm * w.p.head(2 * col);
  return true;
}

}  // namespace ogpoe::lbfgsb_detail
