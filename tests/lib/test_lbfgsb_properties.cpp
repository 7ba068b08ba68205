// L-BFGS-B property tests: random strictly convex quadratics with random boxes (some sides
// infinite, some variables fixed) against the exact KKT solution, failure paths, memory sizes,
// reuse of one solver object, and no heap use on a nonconvex bounded problem at N = 1073.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "alloc_counter.hpp"
#include "lbfgsb_reference/problems.hpp"
#include "ogpoe/lbfgsb.hpp"

namespace {

using ogpoe::LbfgsbStatus;
using ogpoe::lbfgsb_suite::Vec;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// f = 1/2 x'Ax - b'x.
template <int N>
struct DenseQuadratic {
  Eigen::Matrix<double, N, N> A;
  Vec<N> b;
  int calls = 0;
  double operator()(const Vec<N>& x, Vec<N>& g) {
    ++calls;
    g.noalias() = A * x - b;
    return 0.5 * x.dot(g) - 0.5 * b.dot(x);
  }
};

/// Random SPD matrix with eigenvalues in [lambda_min, lambda_max], a random linear term, and a
/// random box: each side finite with probability 0.7, a few variables fixed. The dense algebra of
/// the references (QR here, LLT below) is dynamic-size: one instantiation serves every N.
template <int N>
void random_problem(std::mt19937& rng, DenseQuadratic<N>& q, Vec<N>& lo, Vec<N>& up, Vec<N>& x0,
                    double lambda_min, double lambda_max) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd G(N, N);
  for (Eigen::Index i = 0; i < G.size(); ++i) G(i) = normal(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
  Eigen::VectorXd lambda(N);
  for (int i = 0; i < N; ++i) lambda(i) = lambda_min * std::pow(lambda_max / lambda_min, unit(rng));
  const Eigen::MatrixXd A = Q * lambda.asDiagonal() * Q.transpose();
  q.A = 0.5 * (A + A.transpose());
  for (int i = 0; i < N; ++i) q.b(i) = 3.0 * normal(rng);
  for (int i = 0; i < N; ++i) {
    const double centre = normal(rng);
    lo(i) = unit(rng) < 0.7 ? centre - unit(rng) : -kInf;
    up(i) = unit(rng) < 0.7 ? centre + unit(rng) : kInf;
    if (unit(rng) < 0.08 && std::isfinite(lo(i))) up(i) = lo(i);  // fixed variable
    x0(i) = 4.0 * normal(rng);                                    // often outside the box
  }
}

/// Exact minimiser by enumerating every active set (free / at lower / at upper) and keeping the
/// one that satisfies the KKT conditions; unique because A is positive definite. N small.
template <int N>
Vec<N> exact_by_enumeration(const DenseQuadratic<N>& q, const Vec<N>& lo, const Vec<N>& up) {
  int states[N];
  int total = 1;
  for (int i = 0; i < N; ++i) total *= 3;
  Vec<N> best = Vec<N>::Constant(kNaN);
  double best_violation = kInf;
  for (int code = 0; code < total; ++code) {
    int c = code;
    bool possible = true;
    for (int i = 0; i < N; ++i) {
      states[i] = c % 3;  // 0 free, 1 lower, 2 upper
      c /= 3;
      if ((states[i] == 1 && !std::isfinite(lo(i))) || (states[i] == 2 && !std::isfinite(up(i))))
        possible = false;
      if (lo(i) == up(i) && states[i] != 1) possible = false;  // fixed: always "at lower"
    }
    if (!possible) continue;
    // Solve A_ff x_f = b_f - A_fa x_a with the active variables pinned.
    Vec<N> x = Vec<N>::Zero();
    for (int i = 0; i < N; ++i)
      if (states[i] != 0) x(i) = states[i] == 1 ? lo(i) : up(i);
    Eigen::MatrixXd K = q.A;
    Eigen::VectorXd rhs = q.b - q.A * x;
    for (int i = 0; i < N; ++i) {
      if (states[i] == 0) continue;
      K.row(i).setZero();
      K.col(i).setZero();
      K(i, i) = 1.0;
      rhs(i) = 0.0;
    }
    const Eigen::VectorXd xf = K.llt().solve(rhs);
    for (int i = 0; i < N; ++i)
      if (states[i] == 0) x(i) = xf(i);
    // KKT residual: feasibility of free variables and the sign of the multipliers g_i.
    const Vec<N> g = q.A * x - q.b;
    double violation = 0.0;
    for (int i = 0; i < N; ++i) {
      if (states[i] == 0) {
        violation = std::max(violation, std::max(lo(i) - x(i), x(i) - up(i)));
        violation = std::max(violation, std::fabs(g(i)));
      } else if (lo(i) != up(i)) {
        violation = std::max(violation, states[i] == 1 ? -g(i) : g(i));
      }
    }
    if (violation < best_violation) {
      best_violation = violation;
      best = x;
    }
  }
  EXPECT_LT(best_violation, 1e-9);
  return best;
}

TEST(LbfgsbProperties, RandomBoxedQuadraticsMatchExactKktSolution) {
  constexpr int N = 6;
  ogpoe::Lbfgsb<N> solver;
  ogpoe::LbfgsbOptions opt;
  opt.pgtol = 1e-9;
  opt.factr = 10.0;
  int converged = 0;
  for (unsigned seed = 0; seed < 300; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    DenseQuadratic<N> q;
    Vec<N> lo, up, x;
    random_problem(rng, q, lo, up, x, 0.1, 10.0);
    const Vec<N> xstar = exact_by_enumeration(q, lo, up);
    Vec<N> g;
    const double fstar = q(xstar, g);
    const auto r = solver.minimize(q, x, lo, up, opt);
    ASSERT_NE(r.status, LbfgsbStatus::NonFinite);
    ASSERT_NE(r.status, LbfgsbStatus::InvalidBounds);
    // At factr = 10 the relative-reduction floor is below rounding: a few runs end with the line
    // search unable to decrease f further, at the solution (checked below).
    EXPECT_TRUE(r.status == LbfgsbStatus::Converged || r.status == LbfgsbStatus::LineSearchFailed)
        << to_string(r.status);
    converged += r.status == LbfgsbStatus::Converged;
    EXPECT_TRUE((x - lo).minCoeff() >= 0.0 && (up - x).minCoeff() >= 0.0);
    EXPECT_LE(std::fabs(r.f - fstar), 1e-9 * std::max(1.0, std::fabs(fstar)));
    EXPECT_LT((x - xstar).cwiseAbs().maxCoeff(), 1e-5);
    for (int i = 0; i < N; ++i) {
      if (lo(i) == up(i)) {
        EXPECT_EQ(x(i), lo(i));
      }
    }
  }
  EXPECT_GE(converged, 290);  // measured: 297 of 300
}

TEST(LbfgsbProperties, DefaultTolerancesGiveOneInAMillionOnLargerRandomQuadratics) {
  // N = 40 with Memory = 5 < N: the compact matrix wraps around many times. The exact solution is
  // verified by KKT from the active set of a tight solve (unique: A is positive definite).
  constexpr int N = 40;
  auto solver = std::make_unique<ogpoe::Lbfgsb<N, 5>>();
  for (unsigned seed = 0; seed < 40; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(1000 + seed);
    auto q = std::make_unique<DenseQuadratic<N>>();
    Vec<N> lo, up, x0;
    random_problem(rng, *q, lo, up, x0, 0.05, 20.0);
    // Tight solve, then exact reduced solve on its active set and a KKT check.
    Vec<N> xt = x0;
    ogpoe::LbfgsbOptions tight;
    tight.pgtol = 1e-12;
    tight.factr = 0.0;
    tight.max_iterations = 5000;
    tight.max_evaluations = 10000;
    solver->minimize(*q, xt, lo, up, tight);
    Eigen::MatrixXd K = q->A;
    Vec<N> xa = Vec<N>::Zero();
    for (int i = 0; i < N; ++i)
      if (xt(i) == lo(i) || xt(i) == up(i)) xa(i) = xt(i);
    Eigen::VectorXd rhs = q->b - q->A * xa;
    for (int i = 0; i < N; ++i) {
      if (xa(i) == 0.0 && !(xt(i) == lo(i) || xt(i) == up(i))) continue;
      K.row(i).setZero();
      K.col(i).setZero();
      K(i, i) = 1.0;
      rhs(i) = xa(i);
    }
    const Eigen::VectorXd xs = K.llt().solve(rhs);
    const Vec<N> xstar = xs;
    Vec<N> g;
    const double fstar = (*q)(xstar, g);
    for (int i = 0; i < N; ++i) {
      const bool at_lo = xt(i) == lo(i), at_up = xt(i) == up(i);
      if (!at_lo && !at_up) {
        EXPECT_LT(std::fabs(g(i)), 1e-8);
        EXPECT_TRUE(xstar(i) >= lo(i) && xstar(i) <= up(i));
      } else if (lo(i) != up(i)) {
        EXPECT_GE(at_lo ? g(i) : -g(i), -1e-8);
      }
    }
    // The default options reach f* to 1e-6 relative.
    Vec<N> x = x0;
    const auto r = solver->minimize(*q, x, lo, up);
    EXPECT_EQ(r.status, LbfgsbStatus::Converged);
    EXPECT_LE(std::fabs(r.f - fstar), 1e-6 * std::max(1.0, std::fabs(fstar)));
  }
}

TEST(LbfgsbProperties, ReusingTheSolverGivesIdenticalResults) {
  ogpoe::lbfgsb_suite::Rosenbrock rosen;
  const Vec<10> lo = Vec<10>::Constant(-2.0), up = Vec<10>::Constant(0.7);
  Vec<10> x0;
  for (int i = 0; i < 10; ++i) x0(i) = (i % 2 == 0) ? -1.2 : 1.0;
  ogpoe::Lbfgsb<10> reused;
  // Pollute the workspace with an unrelated problem first.
  Vec<10> x = x0;
  reused.minimize(rosen, x, Vec<10>::Constant(-kInf), Vec<10>::Constant(kInf));
  Vec<10> xa = x0, xb = x0;
  const auto ra = reused.minimize(rosen, xa, lo, up);
  ogpoe::Lbfgsb<10> fresh;
  const auto rb = fresh.minimize(rosen, xb, lo, up);
  EXPECT_EQ(xa, xb);
  EXPECT_EQ(ra.f, rb.f);
  EXPECT_EQ(ra.evaluations, rb.evaluations);
  EXPECT_EQ(ra.iterations, rb.iterations);
}

TEST(LbfgsbProperties, SmallMemoriesStillConverge) {
  ogpoe::lbfgsb_suite::Rosenbrock rosen;
  Vec<10> x0;
  for (int i = 0; i < 10; ++i) x0(i) = (i % 2 == 0) ? -1.2 : 1.0;
  const Vec<10> lo = Vec<10>::Constant(-kInf), up = Vec<10>::Constant(kInf);
  ogpoe::LbfgsbOptions opt;
  opt.max_iterations = 5000;
  opt.max_evaluations = 10000;
  Vec<10> x = x0;
  ogpoe::Lbfgsb<10, 1> m1;
  auto r = m1.minimize(rosen, x, lo, up, opt);
  EXPECT_EQ(r.status, LbfgsbStatus::Converged);
  EXPECT_LT(r.f, 1e-6);
  x = x0;
  ogpoe::Lbfgsb<10, 3> m3;
  r = m3.minimize(rosen, x, lo, up, opt);
  EXPECT_EQ(r.status, LbfgsbStatus::Converged);
  EXPECT_LT(r.f, 1e-6);
  x = x0;
  ogpoe::Lbfgsb<10, 30> m30;  // more pairs than variables
  r = m30.minimize(rosen, x, lo, up, opt);
  EXPECT_EQ(r.status, LbfgsbStatus::Converged);
  EXPECT_LT(r.f, 1e-6);
}

TEST(LbfgsbFailures, AscentGradientFailsTheLineSearchAtTheStartPoint) {
  // The reported gradient has the wrong sign: no step decreases f. SciPy 1.10 returns
  // ABNORMAL_TERMINATION_IN_LNSRCH at x0 after 20 evaluations (its cache hides one repeated x).
  struct Wrong {
    int calls = 0;
    double operator()(const Vec<2>& x, Vec<2>& g) {
      ++calls;
      g = -2.0 * (x - Vec<2>::Ones());
      return (x - Vec<2>::Ones()).squaredNorm();
    }
  } f;
  ogpoe::Lbfgsb<2> solver;
  Vec<2> x(3.0, -2.0);
  const auto r = solver.minimize(f, x, Vec<2>::Constant(-kInf), Vec<2>::Constant(kInf));
  EXPECT_EQ(r.status, LbfgsbStatus::LineSearchFailed);
  EXPECT_EQ(x, Vec<2>(3.0, -2.0));
  EXPECT_DOUBLE_EQ(r.f, 13.0);
  EXPECT_EQ(r.evaluations, f.calls);
  EXPECT_LE(r.evaluations, 1 + 20);
  EXPECT_GE(r.evaluations, 10);
  EXPECT_EQ(r.iterations, 0);
}

TEST(LbfgsbFailures, MaxLinesearchBoundsEvaluationsPerLineSearch) {
  struct Wrong {
    int calls = 0;
    double operator()(const Vec<2>& x, Vec<2>& g) {
      ++calls;
      g = -2.0 * x;
      return x.squaredNorm();
    }
  } f;
  ogpoe::Lbfgsb<2> solver;
  ogpoe::LbfgsbOptions opt;
  opt.max_linesearch = 3;
  Vec<2> x(3.0, -2.0);
  const auto r = solver.minimize(f, x, Vec<2>::Constant(-kInf), Vec<2>::Constant(kInf), opt);
  EXPECT_EQ(r.status, LbfgsbStatus::LineSearchFailed);
  EXPECT_EQ(r.evaluations, 1 + 3);
}

TEST(LbfgsbFailures, NanAfterSeveralIterationsKeepsTheBestFinitePoint) {
  // Rosenbrock that turns NaN once x0 > 0.9: the iterates approach (1, 1) and eventually a trial
  // step crosses into the NaN region after the memory is populated.
  struct Fence {
    int calls = 0;
    double last_finite_f = kNaN;
    double operator()(const Vec<2>& x, Vec<2>& g) {
      ++calls;
      if (x(0) > 0.9) {
        g.setConstant(kNaN);
        return 1.0;  // finite value but non-finite gradient is also NonFinite
      }
      return ogpoe::lbfgsb_suite::Rosenbrock{}(x, g);
    }
  } f;
  ogpoe::Lbfgsb<2> solver;
  Vec<2> x(-1.2, 1.0);
  const auto r = solver.minimize(f, x, Vec<2>::Constant(-kInf), Vec<2>::Constant(kInf));
  EXPECT_EQ(r.status, LbfgsbStatus::NonFinite);
  EXPECT_GT(r.iterations, 3);
  EXPECT_LE(x(0), 0.9);
  Vec<2> g;
  EXPECT_EQ(ogpoe::lbfgsb_suite::Rosenbrock{}(x, g), r.f);
  EXPECT_TRUE(std::isfinite(r.projected_gradient_norm));
  EXPECT_LT(r.f, 24.2);  // better than the start
}

TEST(LbfgsbFailures, NonFiniteStartPointIsRejectedWithoutEvaluating) {
  struct Count {
    int calls = 0;
    double operator()(const Vec<2>& x, Vec<2>& g) {
      ++calls;
      g = x;
      return 0.5 * x.squaredNorm();
    }
  } f;
  ogpoe::Lbfgsb<2> solver;
  Vec<2> x(kNaN, 1.0);
  auto r = solver.minimize(f, x, Vec<2>::Constant(-kInf), Vec<2>::Constant(kInf));
  EXPECT_EQ(r.status, LbfgsbStatus::NonFinite);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_EQ(f.calls, 0);
  // An infinite start inside a half-infinite box cannot be projected to a finite point either.
  x = Vec<2>(kInf, 0.0);
  r = solver.minimize(f, x, Vec<2>::Constant(0.0), Vec<2>::Constant(kInf));
  EXPECT_EQ(r.status, LbfgsbStatus::NonFinite);
  // ... but it can inside a finite box.
  x = Vec<2>(kInf, -kInf);
  r = solver.minimize(f, x, Vec<2>::Constant(-1.0), Vec<2>::Constant(2.0));
  EXPECT_EQ(r.status, LbfgsbStatus::Converged);
  EXPECT_LT(x.cwiseAbs().maxCoeff(), 1e-6);
}

TEST(LbfgsbFailures, InfiniteGradientIsNonFinite) {
  struct InfGrad {
    double operator()(const Vec<3>& x, Vec<3>& g) {
      g = x;
      g(1) = kInf;
      return 0.5 * x.squaredNorm();
    }
  } f;
  ogpoe::Lbfgsb<3> solver;
  Vec<3> x(1, 2, 3);
  const auto r = solver.minimize(f, x, Vec<3>::Constant(-kInf), Vec<3>::Constant(kInf));
  EXPECT_EQ(r.status, LbfgsbStatus::NonFinite);
  EXPECT_EQ(r.evaluations, 1);
}

TEST(LbfgsbFailures, MaxEvaluationsZeroOrOneAndMaxIterationsZero) {
  ogpoe::lbfgsb_suite::Rosenbrock rosen;
  ogpoe::Lbfgsb<2> solver;
  ogpoe::LbfgsbOptions opt;
  opt.max_evaluations = 0;
  Vec<2> x(-1.2, 1.0);
  auto r = solver.minimize(rosen, x, Vec<2>::Constant(-kInf), Vec<2>::Constant(kInf), opt);
  EXPECT_EQ(r.status, LbfgsbStatus::MaxEvaluations);
  EXPECT_EQ(r.evaluations, 0);
  opt.max_evaluations = 1;
  r = solver.minimize(rosen, x, Vec<2>::Constant(-kInf), Vec<2>::Constant(kInf), opt);
  EXPECT_EQ(r.status, LbfgsbStatus::MaxEvaluations);
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_DOUBLE_EQ(r.f, 24.2);
  EXPECT_EQ(x, Vec<2>(-1.2, 1.0));
  opt = {};
  opt.max_iterations = 0;
  r = solver.minimize(rosen, x, Vec<2>::Constant(-kInf), Vec<2>::Constant(kInf), opt);
  EXPECT_EQ(r.status, LbfgsbStatus::MaxIterations);
  EXPECT_EQ(r.evaluations, 1);
}

TEST(LbfgsbAllocation, BoundedRosenbrockAtN1073DoesNotTouchTheHeap) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  constexpr int N = 1073;
  static ogpoe::Lbfgsb<N> solver;  // static storage: the workspace is ~290 KiB
  static Vec<N> x, lo, up;
  for (int i = 0; i < N; ++i) {
    x(i) = (i % 2 == 0) ? -1.2 : 1.0;
    lo(i) = (i % 3 == 0) ? -kInf : -1.5;
    up(i) = (i % 2 == 0) ? 0.8 : kInf;
  }
  ogpoe::lbfgsb_suite::Rosenbrock rosen;
  ogpoe::LbfgsbResult r{};
  std::uint64_t allocations = 0;
  {
    Eigen::internal::set_is_malloc_allowed(false);
    ogpoe::test::AllocationScope scope;
    r = solver.minimize(rosen, x, lo, up);
    allocations = scope.count();
    Eigen::internal::set_is_malloc_allowed(true);
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(r.iterations, 10);
  EXPECT_TRUE(r.status == LbfgsbStatus::Converged || r.status == LbfgsbStatus::MaxIterations)
      << to_string(r.status);
  EXPECT_TRUE((x - lo).minCoeff() >= 0.0 && (up - x).minCoeff() >= 0.0);
}

}  // namespace
