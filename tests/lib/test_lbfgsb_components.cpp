// L-BFGS-B building blocks against dense, explicit computations: the compact BFGS matrix and its
// middle matrix M, the incremental reduced matrix K (after memory wrap-around and free-set
// changes), the breakpoint heap, the generalized Cauchy point and the Moré–Thuente line search.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "ogpoe/lbfgsb/box.hpp"
#include "ogpoe/lbfgsb/cauchy.hpp"
#include "ogpoe/lbfgsb/compact_bfgs.hpp"
#include "ogpoe/lbfgsb/line_search.hpp"
#include "ogpoe/lbfgsb/subspace.hpp"

namespace {

using namespace ogpoe::lbfgsb_detail;
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr int kN = 24;
constexpr int kM = 10;  // the default memory: the size at which GCC 12 miscompiled the shift
using VecN = Eigen::Matrix<double, kN, 1>;
using MatN = Eigen::Matrix<double, kN, kN>;
using IntN = Eigen::Matrix<int, kN, 1>;
using Vec2M = Eigen::Matrix<double, 2 * kM, 1>;

// The components work on views of caller-owned arrays (ogpoe/lbfgsb/workspace.hpp): these own
// them for one component each. Not copyable: the views point into the object itself.
struct Bfgs {
  double ws[kN * kM] = {};
  double wy[kN * kM] = {};
  double square[3 * kM * kM] = {};
  CompactBfgs bfgs{kN, kM, ws, wy, square};
  Bfgs() { bfgs.reset(); }
  Bfgs(const Bfgs&) = delete;
  Bfgs& operator=(const Bfgs&) = delete;
};
struct Middle {
  double square[3 * kM * kM] = {};
  int ints[2 * kN] = {};
  ReducedMiddle middle{kN, kM, square, ints};
  Middle() { middle.reset(); }
  Middle(const Middle&) = delete;
  Middle& operator=(const Middle&) = delete;
};
struct Subspace {
  double wn[4 * kM * kM] = {};
  double small[4 * kM] = {};
  double vectors[2 * kN] = {};
  SubspaceWork work{Mat(wn, 2 * kM, 2 * kM), Vec(small, 2 * kM), Vec(small + 2 * kM, 2 * kM),
                    Vec(vectors, kN), Vec(vectors + kN, kN)};
  Subspace() = default;
  Subspace(const Subspace&) = delete;
  Subspace& operator=(const Subspace&) = delete;
};
struct Cauchy {
  double vectors[2 * kN] = {};
  int order[kN] = {};
  double small[8 * kM] = {};
  CauchyWork work{
      Vec(vectors, kN),           Vec(vectors + kN, kN),       IntVec(order, kN),
      Vec(small, 2 * kM),         Vec(small + 2 * kM, 2 * kM), Vec(small + 4 * kM, 2 * kM),
      Vec(small + 6 * kM, 2 * kM)};
  Cauchy() = default;
  Cauchy(const Cauchy&) = delete;
  Cauchy& operator=(const Cauchy&) = delete;
};

template <class V>
Vec view(V& v) {
  return Vec(v.data(), v.size());
}
template <class V>
ConstVec cview(const V& v) {
  return ConstVec(v.data(), v.size());
}
IntVec iview(IntN& v) {
  return IntVec(v.data(), kN);
}

/// Feeds `count` random curvature pairs (s'y > 0) into `bfgs`.
void feed_pairs(CompactBfgs& bfgs, std::mt19937& rng, int count, ReducedMiddle* middle = nullptr) {
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k = 0; k < count; ++k) {
    VecN s, y;
    for (int i = 0; i < kN; ++i) s(i) = normal(rng);
    for (int i = 0; i < kN; ++i)
      y(i) = s(i) * (1.0 + 0.5 * std::fabs(normal(rng))) + 0.1 * normal(rng);
    const double sty = s.dot(y);
    ASSERT_GT(sty, 0.0);
    const bool was_full = bfgs.col() == kM;
    const bool dropped = bfgs.update(view(s), view(y), sty, y.squaredNorm(), s.squaredNorm());
    EXPECT_EQ(dropped, was_full);
    if (middle) middle->pair_added(dropped);
    ASSERT_TRUE(bfgs.form_t());
  }
}

/// Dense W = [Y, theta S] and M = [[-D, L'], [L, theta S'S]]^-1 in age order.
void dense_compact(const CompactBfgs& bfgs, Eigen::MatrixXd& W, Eigen::MatrixXd& Mmid) {
  const int c = bfgs.col();
  Eigen::MatrixXd S(kN, c), Y(kN, c);
  for (int j = 0; j < c; ++j) {
    S.col(j) = bfgs.ws().col(bfgs.column(j));
    Y.col(j) = bfgs.wy().col(bfgs.column(j));
  }
  const Eigen::MatrixXd SY = S.transpose() * Y;
  Eigen::MatrixXd L = SY.triangularView<Eigen::StrictlyLower>();
  Eigen::MatrixXd Minv(2 * c, 2 * c);
  Minv << -Eigen::MatrixXd(SY.diagonal().asDiagonal()), L.transpose(), L,
      bfgs.theta() * S.transpose() * S;
  Mmid = Minv.inverse();
  W.resize(kN, 2 * c);
  W << Y, bfgs.theta() * S;
}

TEST(LbfgsbCompact, MiddleMatrixProductMatchesDenseInverseAfterWrapAround) {
  std::mt19937 rng(7);
  Bfgs storage;
  CompactBfgs& bfgs = storage.bfgs;
  for (int count : {1, 3, 6, 13}) {  // 23 pairs: the ring buffer wrapped twice
    feed_pairs(bfgs, rng, count);
    const int c = bfgs.col();
    Eigen::MatrixXd W, Mmid;
    dense_compact(bfgs, W, Mmid);
    Vec2M v, p;
    for (int i = 0; i < 2 * c; ++i) v(i) = std::sin(1.0 + i);
    Vec pv = view(p);
    ASSERT_TRUE(bfgs.times_middle(view(v), pv));
    const Eigen::VectorXd expect = Mmid * v.head(2 * c);
    EXPECT_LT((p.head(2 * c) - expect).cwiseAbs().maxCoeff(), 1e-9 * expect.cwiseAbs().maxCoeff())
        << "pairs fed " << count;
  }
  // The last pair satisfies the secant equation B s = y for B = theta I - W M W'.
  Eigen::MatrixXd W, Mmid;
  dense_compact(bfgs, W, Mmid);
  const MatN B = bfgs.theta() * MatN::Identity() - W * Mmid * W.transpose();
  const int newest = bfgs.column(bfgs.col() - 1);
  const VecN s = bfgs.ws().col(newest), y = bfgs.wy().col(newest);
  EXPECT_LT((B * s - y).norm(), 1e-9 * y.norm());
}

TEST(LbfgsbCompact, IncrementalReducedMatrixEqualsFreshFactorisation) {
  // Regression: the incremental products must equal a rebuild after every wrap-around and every
  // change of the free set (GCC 12 -O3 once broke the in-place age shift).
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pick(0, kN - 1);
  Bfgs storage;
  CompactBfgs& bfgs = storage.bfgs;
  Middle incremental_storage;
  ReducedMiddle& incremental = incremental_storage.middle;
  Subspace si, sf;
  SubspaceWork& wi = si.work;
  SubspaceWork& wf = sf.work;
  IntN flag = IntN::Ones();
  for (int step = 0; step < 40; ++step) {
    feed_pairs(bfgs, rng, 1, &incremental);
    const int flips = step % 3;  // 0, 1 or 2 variables change state
    for (int f = 0; f < flips; ++f) flag(pick(rng)) ^= 1;
    IntN index;
    int nfree = 0, iact = kN;
    for (int i = 0; i < kN; ++i) {
      if (flag(i))
        index(nfree++) = i;
      else
        index(--iact) = i;
    }
    if (nfree == 0) continue;
    ASSERT_TRUE(incremental.factor(bfgs, iview(index), nfree, iview(flag), wi));
    Middle fresh;
    ASSERT_TRUE(fresh.middle.factor(bfgs, iview(index), nfree, iview(flag), wf));
    const int c2 = 2 * bfgs.col();
    const Eigen::MatrixXd Ui = wi.wn.topLeftCorner(c2, c2).triangularView<Eigen::Upper>();
    const Eigen::MatrixXd Uf = wf.wn.topLeftCorner(c2, c2).triangularView<Eigen::Upper>();
    EXPECT_LT((Ui - Uf).cwiseAbs().maxCoeff(), 1e-10 * Uf.cwiseAbs().maxCoeff()) << "step " << step;

    // And K = U' diag(-I, I) U equals M^-1 - W'ZZ'W / theta (docs/lbfgsb.md (12)-(13)).
    Eigen::MatrixXd W, Mmid;
    dense_compact(bfgs, W, Mmid);
    Eigen::MatrixXd ZZ = Eigen::MatrixXd::Zero(kN, kN);
    for (int i = 0; i < kN; ++i) ZZ(i, i) = flag(i);
    const Eigen::MatrixXd K = Mmid.inverse() - W.transpose() * ZZ * W / bfgs.theta();
    Eigen::VectorXd sign = Eigen::VectorXd::Ones(c2);
    sign.head(c2 / 2).setConstant(-1.0);
    const Eigen::MatrixXd Kf = Uf.transpose() * sign.asDiagonal() * Uf;
    EXPECT_LT((K - Kf).cwiseAbs().maxCoeff(), 1e-8 * K.cwiseAbs().maxCoeff()) << "step " << step;
  }
}

TEST(LbfgsbCauchy, HeapPopsBreakpointsInIncreasingOrder) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<double, 37, 1> t;
    Eigen::Matrix<int, 37, 1> order;
    for (int i = 0; i < 37; ++i) {
      t(i) = (trial % 5 == 0) ? std::floor(u(rng)) : u(rng);  // some with ties
      order(i) = i;
    }
    const Eigen::Matrix<double, 37, 1> original = t;
    double previous = -1.0;
    for (int n = 37; n >= 1; --n) {
      heap_pop_least(n, t, order, n == 37);
      EXPECT_GE(t(n - 1), previous);
      EXPECT_EQ(t(n - 1), original(order(n - 1)));  // the index travels with its breakpoint
      previous = t(n - 1);
    }
  }
}

TEST(LbfgsbCauchy, CauchyPointMinimisesTheModelAlongTheProjectedPath) {
  // With B = theta I (no pairs) the model along x(t) = P(x - t g) is piecewise quadratic; compare
  // with a dense scan of t.
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  Bfgs storage;
  CompactBfgs& bfgs = storage.bfgs;
  for (int trial = 0; trial < 20; ++trial) {
    bfgs.reset();
    feed_pairs(bfgs, rng, trial % 6);
    Eigen::MatrixXd W, Mmid;
    MatN B = bfgs.theta() * MatN::Identity();
    if (bfgs.col() > 0) {
      dense_compact(bfgs, W, Mmid);
      B -= W * Mmid * W.transpose();
    }
    VecN x, g, lo, up;
    IntN nbd, where;
    for (int i = 0; i < kN; ++i) {
      lo(i) = -std::fabs(normal(rng)) - 0.1;
      up(i) = std::fabs(normal(rng)) + 0.1;
      x(i) = 0.0;
      g(i) = 2.0 * normal(rng);
      nbd(i) = (i % 4 == 3) ? kUnbounded : kBoth;
      if (nbd(i) == kUnbounded) {
        lo(i) = -kInf;
        up(i) = kInf;
      }
      where(i) = nbd(i) == kUnbounded ? kAlwaysFree : kFree;
    }
    Cauchy work;
    VecN xcp;
    const double pg = projected_gradient_norm(view(x), view(g), cview(lo), cview(up), iview(nbd));
    IntVec where_view = iview(where);
    Vec xcp_view = view(xcp);
    ASSERT_TRUE(generalized_cauchy_point(view(x), cview(lo), cview(up), iview(nbd), view(g),
                                         where_view, bfgs, pg, work.work, xcp_view));
    const auto model = [&](const VecN& z) {
      const VecN dz = z - x;
      return g.dot(dz) + 0.5 * dz.dot(B * dz);
    };
    const double mc = model(xcp);
    // The first local minimiser along the path: no point of the path before it is lower, and
    // small moves along the path around it do not decrease the model.
    double best_before = kInf;
    for (int k = 1; k <= 4000; ++k) {
      const double t = 1e-3 * k;
      const VecN z = (x - t * g).cwiseMax(lo).cwiseMin(up);
      best_before = std::min(best_before, model(z));
      if ((z - xcp).norm() < 1e-9) break;
    }
    EXPECT_LE(mc, best_before + 1e-6) << "trial " << trial;
    EXPECT_TRUE((xcp - lo).minCoeff() >= 0.0 && (up - xcp).minCoeff() >= 0.0);
  }
}

struct Phi {
  int kind;
  double operator()(double a, double& d) const {
    switch (kind) {
      case 0:  // Moré–Thuente (5.1): phi = -a / (a^2 + beta), beta = 2
        d = (a * a - 2.0) / ((a * a + 2.0) * (a * a + 2.0));
        return -a / (a * a + 2.0);
      case 1:  // (5.2): phi = (a + beta)^5 - 2 (a + beta)^4, beta = 0.004
        d = 5 * std::pow(a + 0.004, 4) - 8 * std::pow(a + 0.004, 3);
        return std::pow(a + 0.004, 5) - 2 * std::pow(a + 0.004, 4);
      default:  // steep quadratic with the minimiser at 1e-3
        d = 2e6 * (a - 1e-3);
        return 1e6 * (a - 1e-3) * (a - 1e-3);
    }
  }
};

TEST(LbfgsbLineSearch, StrongWolfeOnMoreThuenteTestFunctions) {
  for (int kind = 0; kind < 3; ++kind) {
    for (double stp0 : {1e-3, 1e-1, 1.0, 10.0, 1000.0}) {
      const Phi phi{kind};
      double d0;
      const double f0 = phi(0.0, d0);
      ASSERT_LT(d0, 0.0);
      MoreThuente ls;
      double stp = stp0;
      // Parameters of Moré & Thuente's experiments (Table 5.1, 5.2); a tiny xtol so that only
      // the Wolfe conditions end the search.
      const double ftol = kind == 0 ? 1e-3 : 0.1, gtol = 0.1;
      LineSearchTask task = ls.start(f0, d0, stp, ftol, gtol, 1e-10, 0.0, 1e10);
      int evaluations = 0;
      double f = f0, d = d0;
      while (task == LineSearchTask::Evaluate && evaluations < 40) {
        f = phi(stp, d);
        ++evaluations;
        task = ls.next(f, d, stp);
      }
      SCOPED_TRACE(::testing::Message() << "kind " << kind << " stp0 " << stp0);
      EXPECT_EQ(task, LineSearchTask::Converged);
      EXPECT_LE(f, f0 + ftol * stp * d0);
      EXPECT_LE(std::fabs(d), gtol * std::fabs(d0));
      EXPECT_LE(evaluations, 20);
    }
  }
}

TEST(LbfgsbLineSearch, RejectsInvalidStarts) {
  MoreThuente ls;
  double stp = 2.0;
  EXPECT_EQ(ls.start(0.0, -1.0, stp, 1e-3, 0.9, 0.1, 0.0, 1.0), LineSearchTask::Error);
  stp = 0.5;
  EXPECT_EQ(ls.start(0.0, 1.0, stp, 1e-3, 0.9, 0.1, 0.0, 1.0), LineSearchTask::Error);
  EXPECT_EQ(ls.start(0.0, -1.0, stp, 1e-3, 0.9, 0.1, 0.0, 1.0), LineSearchTask::Evaluate);
}

}  // namespace
