// The 1-D toy of the OGPoE paper (Section IV-A, Fig. 2) over many seeds: RMSE of every fusion
// rule and of the best single expert against the noise-free sinc on [-5, 5], the number of
// experts, and the update time. `--plot-data DIR` also writes the CSV files that
// sim/toy/plot_toy.py turns into docs/results/toy.png.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"
#include "ogpoe/toy/sinc.hpp"

namespace {

constexpr int kM = 10, kK = 32, kB = 20;  // kB: the batch size of the paper's toy
// The capacity of the shape lib/ precompiles (ogpoe/shapes/1x10x1x200.hpp): linked, not compiled.
using Model = ogpoe::OgpoeModel<1, kM, 1, kK, 200>;
using ogpoe::FusionRule;
using ogpoe::toy::SincStream;

struct Variant {
  const char* name;
  double scale;  // x divided by this
  ogpoe::DpMeansRule rule;
};

struct SeedResult {
  double rmse[6];
  double best_single;
  int experts;
  std::vector<double> update_ms;
};

constexpr FusionRule kRules[6] = {FusionRule::GPoE, FusionRule::NLE, FusionRule::MoE,
                                  FusionRule::PoE,  FusionRule::BCM, FusionRule::RBCM};
constexpr const char* kRuleNames[6] = {"OGPoE", "NLE", "MoE", "PoE", "BCM", "rBCM"};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

SeedResult run_seed(Model& model, const Variant& v, unsigned seed, double lambda) {
  const SincStream s(seed);
  model = Model{};
  Model::Config c = Model::Config::paper();
  c.lambda = lambda;
  c.rule = v.rule;
  c.input_scale(0) = v.scale;
  c.fit.signal_variance_lower = 0.05;
  if (model.configure(c) != ogpoe::Status::Ok) std::abort();
  SeedResult r{};
  for (int b = 0; b < SincStream::kTrain / kB; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    if (model.add_batch(s.x.data() + b * kB, s.y.data() + b * kB, kB) != ogpoe::Status::Ok) {
      std::fprintf(stderr, "ogpoe-toy: batch %d of seed %u failed\n", b, seed);
    }
    r.update_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  for (int f = 0; f < 6; ++f) {
    double se = 0.0;
    for (int i = 0; i < SincStream::kTest; ++i) {
      const double e = model.predict(&s.x_test[static_cast<std::size_t>(i)], kRules[f]).mean(0) -
                       s.y_test[static_cast<std::size_t>(i)];
      se += e * e;
    }
    r.rmse[f] = std::sqrt(se / SincStream::kTest);
  }
  r.best_single = 1e9;
  for (int k = 0; k < model.experts(); ++k) {
    double se = 0.0;
    for (int i = 0; i < SincStream::kTest; ++i) {
      const double e = model.predict_expert(k, &s.x_test[static_cast<std::size_t>(i)]).mean(0) -
                       s.y_test[static_cast<std::size_t>(i)];
      se += e * e;
    }
    r.best_single = std::min(r.best_single, std::sqrt(se / SincStream::kTest));
  }
  r.experts = model.experts();
  return r;
}

void write_plot_data(Model& model, const Variant& v, unsigned seed, double lambda,
                     const std::string& dir) {
  run_seed(model, v, seed, lambda);
  const SincStream s(seed);
  const std::string train_path = dir + "/toy_train.csv", pred_path = dir + "/toy_predictions.csv",
                    z_path = dir + "/toy_inducing.csv";
  FILE* f = std::fopen(train_path.c_str(), "w");
  for (int i = 0; i < SincStream::kTrain; ++i)
    std::fprintf(f, "%.9g,%.9g\n", s.x[static_cast<std::size_t>(i)],
                 s.y[static_cast<std::size_t>(i)]);
  std::fclose(f);
  f = std::fopen(pred_path.c_str(), "w");
  std::fprintf(f, "x,truth,mean,std");
  for (int k = 0; k < model.experts(); ++k) std::fprintf(f, ",expert%d", k);
  std::fprintf(f, "\n");
  for (int i = 0; i < SincStream::kTest; ++i) {
    const double x = s.x_test[static_cast<std::size_t>(i)];
    const auto p = model.predict(&x);
    std::fprintf(f, "%.9g,%.9g,%.9g,%.9g", x, s.y_test[static_cast<std::size_t>(i)], p.mean(0),
                 std::sqrt(p.variance()));
    for (int k = 0; k < model.experts(); ++k)
      std::fprintf(f, ",%.9g", model.predict_expert(k, &x).mean(0));
    std::fprintf(f, "\n");
  }
  std::fclose(f);
  f = std::fopen(z_path.c_str(), "w");
  std::fprintf(f, "expert,z,mean_at_z\n");
  for (int k = 0; k < model.experts(); ++k) {
    for (int j = 0; j < kM; ++j) {
      const double z = model.expert(k).Z(0, j) * v.scale;
      std::fprintf(f, "%d,%.9g,%.9g\n", k, z, model.predict_expert(k, &z).mean(0));
    }
  }
  std::fclose(f);
  std::printf("plot data: %s, %s, %s\n", train_path.c_str(), pred_path.c_str(), z_path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 20;
  double lambda = 0.5;
  std::string plot_dir;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--lambda") && i + 1 < argc) {
      lambda = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--plot-data") && i + 1 < argc) {
      plot_dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: ogpoe-toy [--seeds N] [--lambda L] [--plot-data DIR]\n");
      return 2;
    }
  }
  auto model = std::make_unique<Model>();
  const Variant variants[] = {
      {"x / 2.3 (global std), radius rule", 2.3, ogpoe::DpMeansRule::Radius},
      {"raw x, radius rule", 1.0, ogpoe::DpMeansRule::Radius},
      {"x / 2.3, squared-distance rule", 2.3, ogpoe::DpMeansRule::SquaredDistance},
      {"raw x, squared-distance rule", 1.0, ogpoe::DpMeansRule::SquaredDistance},
  };
  std::printf("1-D sinc toy, %d seeds, lambda = %g, M = %d, batches of %d (median [min, max])\n",
              seeds, lambda, kM, kB);
  std::printf("paper: OGPoE 0.059, NLE 0.085, MoE 0.084, best single 0.091, 4 experts\n\n");
  for (const Variant& v : variants) {
    std::vector<std::vector<double>> rm(7);
    std::vector<double> ks, ups;
    for (int s = 0; s < seeds; ++s) {
      const SeedResult r = run_seed(*model, v, static_cast<unsigned>(s), lambda);
      for (int f = 0; f < 6; ++f) rm[static_cast<std::size_t>(f)].push_back(r.rmse[f]);
      rm[6].push_back(r.best_single);
      ks.push_back(r.experts);
      ups.insert(ups.end(), r.update_ms.begin(), r.update_ms.end());
    }
    std::printf("%s\n", v.name);
    for (int f = 0; f < 7; ++f) {
      auto& x = rm[static_cast<std::size_t>(f)];
      std::printf("  %-12s RMSE %.4f [%.4f, %.4f]\n", f < 6 ? kRuleNames[f] : "best single",
                  median(x), *std::min_element(x.begin(), x.end()),
                  *std::max_element(x.begin(), x.end()));
    }
    std::printf("  experts      %.1f [%.0f, %.0f]\n", median(ks),
                *std::min_element(ks.begin(), ks.end()), *std::max_element(ks.begin(), ks.end()));
    std::sort(ups.begin(), ups.end());
    std::printf(
        "  update time  median %.3f ms, p99 %.3f ms, max %.3f ms per batch (%zu batches)\n\n",
        median(ups), ups[static_cast<std::size_t>(0.99 * static_cast<double>(ups.size()))],
        ups.back(), ups.size());
  }
  if (!plot_dir.empty()) write_plot_data(*model, variants[0], 0, lambda, plot_dir);
  return 0;
}
