// L-BFGS-B: basic behaviour, bad inputs and the no-allocation guarantee.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "alloc_counter.hpp"
#include "ogpoe/lbfgsb.hpp"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <int N>
struct Rosenbrock {
  int calls = 0;
  double operator()(const Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, 1>& g) {
    ++calls;
    double f = 0.0;
    g.setZero();
    for (int i = 0; i + 1 < N; ++i) {
      const double a = x(i + 1) - x(i) * x(i);
      const double b = 1.0 - x(i);
      f += 100.0 * a * a + b * b;
      g(i) += -400.0 * a * x(i) - 2.0 * b;
      g(i + 1) += 200.0 * a;
    }
    return f;
  }
};

/// f = 1/2 sum a_i (x_i - c_i)^2.
template <int N>
struct Separable {
  Eigen::Matrix<double, N, 1> a, c;
  int calls = 0;
  double operator()(const Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, 1>& g) {
    ++calls;
    g = (a.array() * (x - c).array()).matrix();
    return 0.5 * (a.array() * (x - c).array().square()).sum();
  }
};

TEST(Lbfgsb, Rosenbrock2dUnbounded) {
  ogpoe::Lbfgsb<2> solver;
  Rosenbrock<2> f;
  Eigen::Vector2d x(-1.2, 1.0);
  const Eigen::Vector2d lo = Eigen::Vector2d::Constant(-kInf), up = Eigen::Vector2d::Constant(kInf);
  const auto r = solver.minimize(f, x, lo, up);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::Converged);
  EXPECT_LT(r.f, 1e-10);
  EXPECT_NEAR(x(0), 1.0, 1e-4);
  EXPECT_NEAR(x(1), 1.0, 1e-4);
  EXPECT_EQ(r.evaluations, f.calls);
  // Stops on the relative-reduction test, like the reference code (SciPy 1.10: 44 evaluations,
  // 36 iterations, |proj g| = 5.4e-5).
  EXPECT_LE(r.evaluations, 53);
}

TEST(Lbfgsb, Rosenbrock2dWithActiveUpperBound) {
  // Minimiser on the boundary x0 = 0.5 (then x1 = 0.25), f = 0.25.
  ogpoe::Lbfgsb<2> solver;
  Rosenbrock<2> f;
  Eigen::Vector2d x(-1.2, 1.0);
  const Eigen::Vector2d lo(-kInf, -kInf), up(0.5, kInf);
  const auto r = solver.minimize(f, x, lo, up);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::Converged);
  EXPECT_NEAR(r.f, 0.25, 1e-8);
  EXPECT_EQ(x(0), 0.5);
  EXPECT_NEAR(x(1), 0.25, 1e-5);
}

TEST(Lbfgsb, SeparableQuadraticHitsItsBoundsExactly) {
  ogpoe::Lbfgsb<5> solver;
  Separable<5> f;
  f.a << 1, 2, 3, 4, 5;
  f.c << -2, 0.5, 3, -0.25, 10;
  Eigen::Matrix<double, 5, 1> lo, up, x;
  lo << -1, -1, -1, -1, -1;
  up << 1, 1, 1, 1, 1;
  x << 7, -9, 0, 0, 0;  // outside the box: projected first
  const auto r = solver.minimize(f, x, lo, up);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::Converged);
  Eigen::Matrix<double, 5, 1> expect;
  expect << -1, 0.5, 1, -0.25, 1;
  EXPECT_LT((x - expect).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(x(0), -1.0);
  EXPECT_EQ(x(2), 1.0);
  EXPECT_EQ(x(4), 1.0);
}

TEST(Lbfgsb, InconsistentBoundsReturnWithoutEvaluating) {
  ogpoe::Lbfgsb<3> solver;
  Separable<3> f;
  f.a.setOnes();
  f.c.setZero();
  Eigen::Vector3d x(0.3, 0.4, 0.5);
  const Eigen::Vector3d x0 = x;
  const Eigen::Vector3d lo(0, 2, 0), up(1, 1, 1);
  const auto r = solver.minimize(f, x, lo, up);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::InvalidBounds);
  EXPECT_EQ(f.calls, 0);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_EQ(x, x0);
  const Eigen::Vector3d lo_nan(0, kNaN, 0);
  EXPECT_EQ(solver.minimize(f, x, lo_nan, up).status, ogpoe::LbfgsbStatus::InvalidBounds);
  const Eigen::Vector3d lo_inf(0, kInf, 0), up_inf(1, kInf, 1);
  EXPECT_EQ(solver.minimize(f, x, lo_inf, up_inf).status, ogpoe::LbfgsbStatus::InvalidBounds);
  EXPECT_EQ(f.calls, 0);
}

TEST(Lbfgsb, TheCoreRefusesAnIncompleteWorkspaceWithoutEvaluating) {
  // The core (lib/src/lbfgsb/minimize.cpp) takes its arrays from the caller: a missing array or
  // a non-positive size is refused before the objective is called.
  struct Counter {
    int calls = 0;
  } counter;
  const auto evaluate = [](void* c) {
    ++static_cast<Counter*>(c)->calls;
    return 0.0;
  };
  double x[2] = {0.0, 0.0}, g[2] = {0.0, 0.0};
  const double lo[2] = {-1.0, -1.0}, up[2] = {1.0, 1.0};
  ogpoe::lbfgsb_detail::Workspace empty;
  EXPECT_EQ(ogpoe::lbfgsb_detail::minimize(empty, evaluate, &counter, x, g, lo, up, {}).status,
            ogpoe::LbfgsbStatus::InvalidBounds);
  ogpoe::lbfgsb_detail::Workspace sized_but_no_arrays;
  sized_but_no_arrays.n = 2;
  sized_but_no_arrays.m = 10;
  EXPECT_EQ(
      ogpoe::lbfgsb_detail::minimize(sized_but_no_arrays, evaluate, &counter, x, g, lo, up, {})
          .status,
      ogpoe::LbfgsbStatus::InvalidBounds);
  EXPECT_EQ(counter.calls, 0);
}

TEST(Lbfgsb, NanObjectiveStopsAtLastFinitePoint) {
  // f is finite only for x < 1.5; the first steps jump past it towards the minimiser at 3.
  struct Partial {
    int calls = 0;
    double operator()(const Eigen::Matrix<double, 1, 1>& x, Eigen::Matrix<double, 1, 1>& g) {
      ++calls;
      if (x(0) >= 1.5) {
        g(0) = kNaN;
        return kNaN;
      }
      g(0) = x(0) - 3.0;
      return 0.5 * (x(0) - 3.0) * (x(0) - 3.0);
    }
  } f;
  ogpoe::Lbfgsb<1> solver;
  Eigen::Matrix<double, 1, 1> x(0.0), lo(-kInf), up(kInf);
  const auto r = solver.minimize(f, x, lo, up);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::NonFinite);
  EXPECT_TRUE(std::isfinite(r.f));
  EXPECT_LT(x(0), 1.5);
  EXPECT_DOUBLE_EQ(r.f, 0.5 * (x(0) - 3.0) * (x(0) - 3.0));
  EXPECT_EQ(r.evaluations, f.calls);
}

TEST(Lbfgsb, NanAtStartIsReported) {
  struct AlwaysNan {
    double operator()(const Eigen::Vector2d&, Eigen::Vector2d& g) {
      g.setZero();
      return kNaN;
    }
  } f;
  ogpoe::Lbfgsb<2> solver;
  Eigen::Vector2d x(1, 2);
  const auto r =
      solver.minimize(f, x, Eigen::Vector2d::Constant(-kInf), Eigen::Vector2d::Constant(kInf));
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::NonFinite);
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_EQ(x, Eigen::Vector2d(1, 2));
}

TEST(Lbfgsb, ZeroWidthBoxIsFixed) {
  ogpoe::Lbfgsb<3> solver;
  Separable<3> f;
  f.a.setOnes();
  f.c << 5, 5, 5;
  Eigen::Vector3d x(0, 0, 0);
  const Eigen::Vector3d lo(1, -kInf, 2), up(1, kInf, 2);
  const auto r = solver.minimize(f, x, lo, up);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::Converged);
  EXPECT_EQ(x(0), 1.0);
  EXPECT_EQ(x(2), 2.0);
  EXPECT_NEAR(x(1), 5.0, 1e-6);
  // Every variable fixed: converged at once, one evaluation.
  const Eigen::Vector3d all(1, 1, 1);
  Separable<3> g = f;
  g.calls = 0;
  const auto r2 = solver.minimize(g, x, all, all);
  EXPECT_EQ(r2.status, ogpoe::LbfgsbStatus::Converged);
  EXPECT_EQ(r2.evaluations, 1);
  EXPECT_EQ(x, all);
}

TEST(Lbfgsb, OneVariable) {
  ogpoe::Lbfgsb<1> solver;
  Separable<1> f;
  f.a << 4.0;
  f.c << -3.0;
  Eigen::Matrix<double, 1, 1> x(10.0), lo(-kInf), up(kInf);
  auto r = solver.minimize(f, x, lo, up);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::Converged);
  EXPECT_NEAR(x(0), -3.0, 1e-6);
  Eigen::Matrix<double, 1, 1> lo2(-1.0);
  x(0) = 10.0;
  r = solver.minimize(f, x, lo2, up);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::Converged);
  EXPECT_EQ(x(0), -1.0);
  EXPECT_DOUBLE_EQ(r.f, 2.0 * 4.0);
}

TEST(Lbfgsb, RespectsIterationAndEvaluationLimits) {
  ogpoe::Lbfgsb<10> solver;
  Rosenbrock<10> f;
  Eigen::Matrix<double, 10, 1> x = Eigen::Matrix<double, 10, 1>::Constant(-1.2);
  const auto lo = Eigen::Matrix<double, 10, 1>::Constant(-kInf);
  const auto up = Eigen::Matrix<double, 10, 1>::Constant(kInf);
  ogpoe::LbfgsbOptions opt;
  opt.max_iterations = 5;
  auto r = solver.minimize(f, x, lo, up, opt);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::MaxIterations);
  EXPECT_EQ(r.iterations, 5);
  opt = {};
  opt.max_evaluations = 7;
  f.calls = 0;
  x.setConstant(-1.2);
  r = solver.minimize(f, x, lo, up, opt);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::MaxEvaluations);
  EXPECT_EQ(r.evaluations, 7);
  EXPECT_EQ(f.calls, 7);
  Eigen::Matrix<double, 10, 1> g;
  EXPECT_DOUBLE_EQ(f(x, g), r.f);  // x and f are consistent
}

TEST(Lbfgsb, MinimizeDoesNotAllocateAtN1073) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  constexpr int N = 1073;
  auto solver = std::make_unique<ogpoe::Lbfgsb<N>>();  // big workspace: heap, before counting
  auto f = std::make_unique<Separable<N>>();
  for (int i = 0; i < N; ++i) {
    f->a(i) = 1.0 + 10.0 * i / N;
    f->c(i) = std::sin(0.37 * i) * 2.0;
  }
  auto x = std::make_unique<Eigen::Matrix<double, N, 1>>();
  const auto lo =
      std::make_unique<Eigen::Matrix<double, N, 1>>(Eigen::Matrix<double, N, 1>::Constant(-1.0));
  const auto up =
      std::make_unique<Eigen::Matrix<double, N, 1>>(Eigen::Matrix<double, N, 1>::Constant(1.0));
  x->setConstant(0.1);
  ogpoe::LbfgsbResult r{};
  {
    Eigen::internal::set_is_malloc_allowed(false);
    ogpoe::test::AllocationScope scope;
    r = solver->minimize(*f, *x, *lo, *up);
    EXPECT_EQ(scope.count(), 0u);
    Eigen::internal::set_is_malloc_allowed(true);
  }
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::Converged);
  // Exact solution: the clamped centre. factr = 1e7 stops at ~1e-8 relative reduction, which
  // leaves x within ~1e-3 (SciPy 1.10 stops at the same point: max error 4.3e-4).
  Eigen::Matrix<double, N, 1> g;
  const Eigen::Matrix<double, N, 1> xstar = f->c.cwiseMax(-1.0).cwiseMin(1.0);
  const double fstar = (*f)(xstar, g);
  EXPECT_LE(std::fabs(r.f - fstar), 1e-6 * std::fabs(fstar));
  EXPECT_LT((*x - xstar).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LE(r.evaluations, 20);
}

}  // namespace

namespace {

// Runs everywhere, including the sanitizer builds where allocation counting is unavailable: with
// assertions enabled (debug presets) any heap allocation by Eigen inside minimize() aborts.
TEST(Lbfgsb, EigenNoMallocGuardHoldsAtN1073) {
  constexpr int N = 1073;
  static ogpoe::Lbfgsb<N> solver;
  static Rosenbrock<N> f;
  static Eigen::Matrix<double, N, 1> x, lo, up;
  for (int i = 0; i < N; ++i) {
    x(i) = (i % 2 == 0) ? -1.2 : 1.0;
    lo(i) = -2.0;
    up(i) = (i % 4 == 0) ? 0.5 : kInf;
  }
  Eigen::internal::set_is_malloc_allowed(false);
  const auto r = solver.minimize(f, x, lo, up);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(r.status, ogpoe::LbfgsbStatus::Converged) << to_string(r.status);
  EXPECT_EQ(r.evaluations, f.calls);
  EXPECT_TRUE((x - lo).minCoeff() >= 0.0 && (up - x).minCoeff() >= 0.0);
}

}  // namespace
