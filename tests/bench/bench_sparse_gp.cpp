// Sparse GP expert: one bound + gradient evaluation, one full online update, and predict(), at
// the shapes (D=1 M=10 N=20; D=6 M=25 R=3 N=50; D=21 M=50 N=100). Each benchmark runs 15
// repetitions and reports median, p99 and max across them (scripts: docs/results/expert_bench.md).
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/shapes/21x50x1x200.hpp"
#include "ogpoe/shapes/6x25x3x200.hpp"
#include "ogpoe/sparse_gp/expert_trainer.hpp"
#include "ogpoe/sparse_gp/predictor.hpp"

namespace {

// The shipped shapes' batch capacity (ogpoe::shapes): a batch of N samples costs in proportion to
// N inside it, so the figures are those of a trainer sized exactly N.
constexpr int kCapacity = 200;

double quantile(const std::vector<double>& v, double q) {
  std::vector<double> s(v);
  std::sort(s.begin(), s.end());
  return s[std::min(s.size() - 1, static_cast<std::size_t>(q * static_cast<double>(s.size())))];
}

template <int D, int M, int R, int N>
struct Fixture {
  ogpoe::ExpertTrainer<D, M, R, kCapacity> trainer;
  ogpoe::SparseGpExpert<D, M, R> expert;
  // The data (8 batches; 134 KB at D = 21): on the heap, set up before anything is timed.
  Eigen::Matrix<double, D, Eigen::Dynamic> X = Eigen::Matrix<double, D, Eigen::Dynamic>(D, N * 8);
  Eigen::Matrix<double, R, Eigen::Dynamic> Y = Eigen::Matrix<double, R, Eigen::Dynamic>(R, N * 8);
  ogpoe::ExpertFitOptions options;

  Fixture() {
    std::mt19937 rng(42);
    std::normal_distribution<double> nd(0.0, 1.0);
    // A smooth function streamed in input order (the robot's situation), 8 batches.
    for (int i = 0; i < N * 8; ++i) {
      for (int d = 0; d < D; ++d) X(d, i) = 0.6 * nd(rng) + 0.02 * i / N;
      for (int r = 0; r < R; ++r)
        Y(r, i) = std::sin(X.col(i).sum() / std::sqrt(D) + r) + 0.1 * nd(rng);
    }
    options.lengthscale_upper = 2.0 * 3.5;
    expert.hyper.kernel.log_ell.setConstant(std::log(1.5));
    expert.hyper.log_sn2 = std::log(0.05);
    // Warm state: the first seven batches.
    for (int b = 0; b < 7; ++b)
      trainer.update(expert, X.col(b * N).data(), Y.col(b * N).data(), N, options);
  }
};

template <int D, int M, int R, int N>
Fixture<D, M, R, N>& fixture() {
  static auto f = std::make_unique<Fixture<D, M, R, N>>();
  return *f;
}

template <int D, int M, int R, int N>
void BM_BoundAndGradient(benchmark::State& state) {
  auto& f = fixture<D, M, R, N>();
  auto& bound = f.trainer.bound();
  bound.set_batch(f.X.col(7 * N).data(), f.Y.col(7 * N).data(), N);
  bound.set_old_posterior(f.expert.Z, f.expert.P, f.expert.H, f.expert.const_term);
  typename ogpoe::OnlineBound<D, M, R, kCapacity>::Gradient g;
  double F = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bound.evaluate(f.expert.hyper, f.expert.Z, 1e-6, F, &g));
    benchmark::DoNotOptimize(F);
  }
}

template <int D, int M, int R, int N>
void BM_FullUpdate(benchmark::State& state) {
  auto& f = fixture<D, M, R, N>();
  const auto start = f.expert;
  ogpoe::ExpertUpdateReport rep;
  double iters = 0, evals = 0, count = 0;
  for (auto _ : state) {
    state.PauseTiming();
    f.expert = start;
    state.ResumeTiming();
    f.trainer.update(f.expert, f.X.col(7 * N).data(), f.Y.col(7 * N).data(), N, f.options, &rep);
    iters += rep.iterations;
    evals += rep.evaluations;
    ++count;
  }
  f.expert = start;
  state.counters["iterations"] = iters / count;
  state.counters["evaluations"] = evals / count;
}

template <int D, int M, int R, int N>
void BM_Predict(benchmark::State& state) {
  auto& f = fixture<D, M, R, N>();
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.expert.predict(f.X.col(i)));
    i = (i + 1) % (8 * N);
  }
}

// The same prediction through the trivially copyable GpPredictor of a model snapshot: what the
// RT loop calls (sf2 and sn2 cached, so no scalar exp).
template <int D, int M, int R, int N>
void BM_PredictorPredict(benchmark::State& state) {
  auto& f = fixture<D, M, R, N>();
  static ogpoe::GpPredictor<D, M, R> predictor;
  predictor.load(f.expert);
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(predictor.predict(f.X.col(i)));
    i = (i + 1) % (8 * N);
  }
}

#define OGPOE_EXPERT_BENCH(fn, D, M, R, N)                                                       \
  BENCHMARK_TEMPLATE(fn, D, M, R, N)                                                             \
      ->Repetitions(15)                                                                          \
      ->ReportAggregatesOnly(true)                                                               \
      ->ComputeStatistics("p99", [](const std::vector<double>& v) { return quantile(v, 0.99); }) \
      ->ComputeStatistics("max", [](const std::vector<double>& v) {                              \
        return *std::max_element(v.begin(), v.end());                                            \
      })

OGPOE_EXPERT_BENCH(BM_BoundAndGradient, 1, 10, 1, 20);
OGPOE_EXPERT_BENCH(BM_BoundAndGradient, 6, 25, 3, 50);
OGPOE_EXPERT_BENCH(BM_BoundAndGradient, 21, 50, 1, 100);
OGPOE_EXPERT_BENCH(BM_FullUpdate, 1, 10, 1, 20)->Unit(benchmark::kMillisecond);
OGPOE_EXPERT_BENCH(BM_FullUpdate, 6, 25, 3, 50)->Unit(benchmark::kMillisecond);
OGPOE_EXPERT_BENCH(BM_FullUpdate, 21, 50, 1, 100)->Unit(benchmark::kMillisecond);
OGPOE_EXPERT_BENCH(BM_Predict, 1, 10, 1, 20);
OGPOE_EXPERT_BENCH(BM_Predict, 6, 25, 3, 50);
OGPOE_EXPERT_BENCH(BM_Predict, 21, 50, 1, 100);
OGPOE_EXPERT_BENCH(BM_PredictorPredict, 6, 25, 3, 50);
OGPOE_EXPERT_BENCH(BM_PredictorPredict, 21, 50, 1, 100);

}  // namespace
