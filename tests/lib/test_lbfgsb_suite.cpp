// L-BFGS-B on the standard test suite: every problem reaches its known optimum (1e-6 relative in
// f, with the same max(|f|, 1) scaling as the factr test), stays feasible, and the median number
// of evaluations is at most 1.2x SciPy's (reference Fortran v3.0) on the same problems, starting
// points and options. Reference values: lbfgsb_reference/scipy_reference.inc (generate.py).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "lbfgsb_reference/problems.hpp"
#include "ogpoe/lbfgsb.hpp"

namespace {

using namespace ogpoe::lbfgsb_suite;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Reference {
  const char* name;
  int n;
  int nfev;
  int nit;
  double f_scipy;
  double f_star;
};

const Reference kReference[] = {
#include "lbfgsb_reference/scipy_reference.inc"
};

ogpoe::LbfgsbOptions suite_options() {
  ogpoe::LbfgsbOptions o;  // m = 10, pgtol = 1e-5, factr = 1e7, 20 evaluations per line search
  o.max_iterations = 2000;
  o.max_evaluations = 5000;
  return o;
}

struct Outcome {
  int n = 0;
  ogpoe::LbfgsbResult result{};
  bool feasible = false;
  double f_at_x = 0.0;  // objective recomputed at the returned x
};

template <int N, class F>
Outcome solve(const F& objective, Vec<N> x, const Vec<N>& lo, const Vec<N>& up) {
  auto solver = std::make_unique<ogpoe::Lbfgsb<N>>();
  int calls = 0;
  auto counted = [&](const Vec<N>& v, Vec<N>& g) {
    ++calls;
    return objective(v, g);
  };
  Outcome o;
  o.n = N;
  o.result = solver->minimize(counted, x, lo, up, suite_options());
  EXPECT_EQ(calls, o.result.evaluations);
  o.feasible = ((x - lo).minCoeff() >= 0.0) && ((up - x).minCoeff() >= 0.0);
  Vec<N> g;
  o.f_at_x = objective(x, g);
  return o;
}

template <int N>
Vec<N> constant(double v) {
  return Vec<N>::Constant(v);
}
template <int N>
Vec<N> alternating() {
  Vec<N> x;
  for (int i = 0; i < N; ++i) x(i) = (i % 2 == 0) ? -1.2 : 1.0;
  return x;
}
template <int N>
TridiagonalQuadratic<N> tridiagonal(double diag) {
  TridiagonalQuadratic<N> q;
  q.diag = diag;
  return q;
}

Outcome run_case(const char* name) {
  const auto is = [name](const char* s) { return std::strcmp(name, s) == 0; };
  if (is("rosen2_free"))
    return solve<2>(Rosenbrock{}, Vec<2>(-1.2, 1), constant<2>(-kInf), constant<2>(kInf));
  if (is("rosen2_free_far"))
    return solve<2>(Rosenbrock{}, Vec<2>(2, -2), constant<2>(-kInf), constant<2>(kInf));
  if (is("rosen2_upper_active"))
    return solve<2>(Rosenbrock{}, Vec<2>(-1.2, 1), constant<2>(-kInf), Vec<2>(0.5, kInf));
  if (is("rosen2_start_outside"))
    return solve<2>(Rosenbrock{}, Vec<2>(3, 3), Vec<2>(-2, -1), Vec<2>(0.5, 2));
  if (is("rosen2_start_on_bound"))
    return solve<2>(Rosenbrock{}, Vec<2>(0.5, -1), Vec<2>(-1, -1), Vec<2>(0.5, 1));
  if (is("rosen10_free"))
    return solve<10>(Rosenbrock{}, alternating<10>(), constant<10>(-kInf), constant<10>(kInf));
  if (is("rosen10_box"))
    return solve<10>(Rosenbrock{}, alternating<10>(), constant<10>(-2), constant<10>(0.7));
  if (is("rosen100_free"))
    return solve<100>(Rosenbrock{}, alternating<100>(), constant<100>(-kInf), constant<100>(kInf));
  if (is("rosen100_box")) {
    Vec<100> up;
    for (int i = 0; i < 100; ++i) up(i) = (i % 2 == 0) ? 0.8 : kInf;
    return solve<100>(Rosenbrock{}, alternating<100>(), constant<100>(-kInf), up);
  }
  if (is("driver1_25")) {
    Vec<25> lo;
    for (int i = 0; i < 25; ++i) lo(i) = (i % 2 == 0) ? 1.0 : -100.0;
    return solve<25>(Driver1{}, constant<25>(3), lo, constant<25>(100));
  }
  const Vec<4> powell_x0(3, -1, 0, 1);
  if (is("powell4_free"))
    return solve<4>(Powell{}, powell_x0, constant<4>(-kInf), constant<4>(kInf));
  if (is("powell20_free")) {
    Vec<20> x0;
    for (int k = 0; k < 5; ++k) x0.segment<4>(4 * k) = powell_x0;
    return solve<20>(Powell{}, x0, constant<20>(-kInf), constant<20>(kInf));
  }
  if (is("powell4_box"))
    return solve<4>(Powell{}, powell_x0, Vec<4>(0.1, -kInf, -kInf, -kInf),
                    Vec<4>(100, kInf, kInf, kInf));
  if (is("beale_free"))
    return solve<2>(Beale{}, Vec<2>(1, 1), constant<2>(-kInf), constant<2>(kInf));
  if (is("beale_box")) return solve<2>(Beale{}, Vec<2>(1, 1), constant<2>(-4.5), constant<2>(2.5));
  if (is("beale_start_outside"))
    return solve<2>(Beale{}, Vec<2>(5, -1), Vec<2>(0, 0), Vec<2>(3.5, 1));
  if (is("wood_free"))
    return solve<4>(Wood{}, Vec<4>(-3, 1, -3, 1), constant<4>(-kInf), constant<4>(kInf));
  if (is("wood_box"))
    return solve<4>(Wood{}, Vec<4>(-3, -1, -3, -1), constant<4>(-10), constant<4>(0.8));
  if (is("trid6_free"))
    return solve<6>(Trid{}, constant<6>(0), constant<6>(-kInf), constant<6>(kInf));
  if (is("trid10_domain"))
    return solve<10>(Trid{}, constant<10>(0), constant<10>(-100), constant<10>(100));
  if (is("trid10_upper_active"))
    return solve<10>(Trid{}, constant<10>(0), constant<10>(-100), constant<10>(20));
  if (is("quad10_degenerate")) {
    auto q = tridiagonal<10>(4.0);
    Vec<10> target;
    target << 0.0, 0.5, 1.0, 0.0, 0.25, 1.0, 0.0, 0.75, 0.0, 1.0;
    q.apply(target, q.b);
    return solve<10>(q, constant<10>(0.5), constant<10>(0), constant<10>(1));
  }
  if (is("quad10_fixed")) {
    auto q = tridiagonal<10>(3.0);
    for (int i = 0; i < 10; ++i) q.b(i) = std::cos(0.9 * i) * 4.0;
    Vec<10> lo, up;
    lo << -1.0, 0.3, -1.0, -1.0, -0.5, -0.5, -1.0, 2.0, -1.0, -1.0;
    up << 1.0, 0.3, 1.0, 1.0, -0.5, 1.0, 1.0, 2.0, 1.0, 1.0;
    return solve<10>(q, constant<10>(0), lo, up);
  }
  if (is("quad1000_box")) {
    auto q = std::make_unique<TridiagonalQuadratic<1000>>(tridiagonal<1000>(2.5));
    for (int i = 0; i < 1000; ++i) q->b(i) = 3.0 * std::sin(0.7 * i) + 0.5;
    return solve<1000>(*q, constant<1000>(0), constant<1000>(-1), constant<1000>(1));
  }
  if (is("quad20_start_outside"))
    return solve<20>(DiagonalQuadratic<20>(3.0), constant<20>(5), constant<20>(-1),
                     constant<20>(1.5));
  if (is("quad50_illcond_free"))
    return solve<50>(DiagonalQuadratic<50>(4.0), constant<50>(0), constant<50>(-kInf),
                     constant<50>(kInf));
  if (is("helical3_free"))
    return solve<3>(Helical{}, Vec<3>(-1, 0, 0), constant<3>(-kInf), constant<3>(kInf));
  if (is("styblinski10_box"))
    return solve<10>(StyblinskiTang{}, constant<10>(0), constant<10>(-5), constant<10>(5));
  ADD_FAILURE() << "no C++ definition for reference case " << name;
  return {};
}

class LbfgsbSuite : public ::testing::TestWithParam<Reference> {};

TEST_P(LbfgsbSuite, ReachesTheKnownOptimum) {
  const Reference& ref = GetParam();
  const Outcome o = run_case(ref.name);
  ASSERT_EQ(o.n, ref.n);
  EXPECT_EQ(o.result.status, ogpoe::LbfgsbStatus::Converged) << to_string(o.result.status);
  EXPECT_TRUE(o.feasible);
  EXPECT_EQ(o.f_at_x, o.result.f);
  const double scale = std::max(std::fabs(ref.f_star), 1.0);
  EXPECT_LE(std::fabs(o.result.f - ref.f_star), 1e-6 * scale)
      << "f = " << o.result.f << ", f* = " << ref.f_star;
  // Never worse than the reference solver's own answer by more than the tolerance.
  EXPECT_LE(o.result.f - ref.f_scipy, 1e-6 * scale);
}

INSTANTIATE_TEST_SUITE_P(Problems, LbfgsbSuite, ::testing::ValuesIn(kReference),
                         [](const ::testing::TestParamInfo<Reference>& info) {
                           return std::string(info.param.name);
                         });

TEST(LbfgsbSuiteSummary, AtLeast25ProblemsAndMedianEvaluationsWithin1p2xScipy) {
  constexpr int kCases = static_cast<int>(sizeof(kReference) / sizeof(kReference[0]));
  ASSERT_GE(kCases, 25);
  std::vector<double> ratios;
  int ours_total = 0, scipy_total = 0;
  std::printf("%-24s %5s | %5s %5s | %5s %5s | %7s\n", "problem", "n", "nfev", "nit", "scipy",
              "nit", "ratio");
  for (const Reference& ref : kReference) {
    const Outcome o = run_case(ref.name);
    const double ratio = static_cast<double>(o.result.evaluations) / ref.nfev;
    ratios.push_back(ratio);
    ours_total += o.result.evaluations;
    scipy_total += ref.nfev;
    std::printf("%-24s %5d | %5d %5d | %5d %5d | %7.3f\n", ref.name, ref.n, o.result.evaluations,
                o.result.iterations, ref.nfev, ref.nit, ratio);
  }
  std::sort(ratios.begin(), ratios.end());
  const double median =
      (kCases % 2 == 1) ? ratios[kCases / 2] : 0.5 * (ratios[kCases / 2 - 1] + ratios[kCases / 2]);
  std::printf("median ratio %.3f, max %.3f, total evaluations %d vs scipy %d\n", median,
              ratios.back(), ours_total, scipy_total);
  EXPECT_LE(median, 1.2);
}

}  // namespace
