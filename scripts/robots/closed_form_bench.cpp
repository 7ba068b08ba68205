// The cost of one expert update at D 21, M 50, N 100 with no L-BFGS-B iteration: the closed form
// against the optimiser path that evaluates F with its gradient once (max_iterations 1,
// max_evaluations 1: the cost of the zero-iteration path before 2026-12-21, plus the search
// direction). docs/results/robots.md, "No L-BFGS-B in the expert updates". Build:
//   g++ -std=c++17 -O3 -DNDEBUG -march=x86-64-v3 -Ilib/include -Ibuild/lib/include \
//       -isystem /usr/include/eigen3 scripts/robots/closed_form_bench.cpp -o closed_form_bench
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>
#include "ogpoe/sparse_gp/expert_trainer.hpp"
constexpr int D = 21, M = 50, N = 100;
static ogpoe::ExpertTrainer<D, M, 1, 200> trainer;
static ogpoe::SparseGpExpert<D, M, 1> e0, e;
static std::vector<double> Xv(D*N * 11), Yv(N * 11);
int main() {
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (auto& v : Xv) v = 0.5 * nd(rng);
  for (int i = 0; i < N * 11; ++i) Yv[i] = std::sin(Xv[i * D]) + 0.1 * nd(rng);
  e0.hyper.kernel.log_ell.setConstant(std::log(1.5));
  for (int variant = 0; variant < 2; ++variant) {
    for (const bool frozen : {false, true}) {
      ogpoe::ExpertFitOptions o;
      o.freeze_hyperparameters = frozen;
      o.max_iterations =
          variant == 0 ? 0 : 1;  // 0: closed form; 1 + 1 evaluation: the old path's cost
      if (variant == 1) o.max_evaluations = 1;
      std::vector<double> t;
      for (int rep = 0; rep < 30; ++rep) {
        e = e0;
        trainer.update(e, Xv.data(), Yv.data(), N, o);  // first batch
        for (int b = 1; b < 11; ++b) {
          const auto s = std::chrono::steady_clock::now();
          trainer.update(e, Xv.data() + b * N * D, Yv.data() + b * N, N, o);
          t.push_back(
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s)
                  .count());
        }
      }
      std::sort(t.begin(), t.end());
      std::printf("%s %s: update ms median %.3f p10 %.3f p90 %.3f (n %zu)\n",
                  variant == 0 ? "closed form" : "optimiser, 1 evaluation (old path)",
                  frozen ? "frozen theta" : "theta free, it0", t[t.size() / 2], t[t.size() / 10],
                  t[t.size() * 9 / 10], t.size());
    }
  }
}
