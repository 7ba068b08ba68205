// L-BFGS-B cost at the sizes the experts use: N = 10, 100 and 1073 (D = 21, M = 50 expert: 21*50
// inducing coordinates + 23 hyperparameters). Each benchmark iteration is one full minimize() from
// the same start; counters give evaluations and iterations to convergence and the time per
// L-BFGS-B iteration (solver + objective; the objectives are cheap, O(N), so the solver dominates).
// Repetitions with median / p99 / max aggregates: docs/lbfgsb.md.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "../lib/lbfgsb_reference/problems.hpp"
#include "ogpoe/lbfgsb.hpp"

namespace {

using ogpoe::lbfgsb_suite::Vec;
constexpr double kInf = std::numeric_limits<double>::infinity();

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

template <int N, class Objective>
void run(benchmark::State& state, Objective& objective, const Vec<N>& x0, const Vec<N>& lo,
         const Vec<N>& up) {
  static ogpoe::Lbfgsb<N> solver;  // workspace outside the timed loop, like in the runtime
  static Vec<N> x;
  ogpoe::LbfgsbResult r{};
  double total_iterations = 0.0;
  for (auto _ : state) {
    x = x0;
    r = solver.minimize(objective, x, lo, up);
    benchmark::DoNotOptimize(r);
    benchmark::ClobberMemory();
    total_iterations += r.iterations;
  }
  if (r.status != ogpoe::LbfgsbStatus::Converged) state.SkipWithError(to_string(r.status));
  state.counters["evaluations"] = r.evaluations;
  state.counters["iterations"] = r.iterations;
  state.counters["time_per_iteration"] = benchmark::Counter(
      total_iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

/// Chained Rosenbrock from the alternating start, upper bound 0.8 on even coordinates and lower
/// bound -1.5 on two thirds of them: nonconvex, bounds active at the solution.
template <int N>
void BM_LbfgsbRosenbrockBounded(benchmark::State& state) {
  static Vec<N> x0, lo, up;
  for (int i = 0; i < N; ++i) {
    x0(i) = (i % 2 == 0) ? -1.2 : 1.0;
    lo(i) = (i % 3 == 0) ? -kInf : -1.5;
    up(i) = (i % 2 == 0) ? 0.8 : kInf;
  }
  ogpoe::lbfgsb_suite::Rosenbrock f;
  run<N>(state, f, x0, lo, up);
}

/// Tridiagonal convex quadratic (diag 2.5) in the box [-1, 1]^N: many active bounds.
template <int N>
void BM_LbfgsbQuadraticBox(benchmark::State& state) {
  static Vec<N> x0, lo, up;
  static ogpoe::lbfgsb_suite::TridiagonalQuadratic<N> q;
  q.diag = 2.5;
  for (int i = 0; i < N; ++i) q.b(i) = 3.0 * std::sin(0.7 * i) + 0.5;
  x0.setZero();
  lo.setConstant(-1.0);
  up.setConstant(1.0);
  run<N>(state, q, x0, lo, up);
}

void statistics(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMicrosecond)
      ->Repetitions(30)
      ->ReportAggregatesOnly(true)
      ->ComputeStatistics("p99", [](const std::vector<double>& v) { return percentile(v, 0.99); })
      ->ComputeStatistics("max", [](const std::vector<double>& v) {
        return *std::max_element(v.begin(), v.end());
      });
}

BENCHMARK_TEMPLATE(BM_LbfgsbRosenbrockBounded, 10)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_LbfgsbRosenbrockBounded, 100)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_LbfgsbRosenbrockBounded, 1073)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_LbfgsbQuadraticBox, 10)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_LbfgsbQuadraticBox, 100)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_LbfgsbQuadraticBox, 1073)->Apply(statistics);

}  // namespace
