// One OGPoE stream over a SARCOS data set for a compile-time shape (M inducing points, R joints):
// the paper's protocol (whole-training-set standardisation, batches in file order, test-set
// evaluation) plus prequential error and cost. Every fusion rule is scored on the same trained
// model (fusion does not affect training).
#pragma once

#include <time.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "ogpoe/ogpoe_model.hpp"
#include "sarcos_data.hpp"

namespace sarcos {

inline constexpr int kMaxExperts =
    512;  // lambda 3.5 opens 82, lambda 2.0 about 300 (docs/results/sarcos.md)
inline constexpr int kMaxBatch = 200;

struct Summary3 {
  double median = 0, p99 = 0, max = 0;
};
inline Summary3 summarize3(std::vector<double> v) {
  Summary3 s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p99 =
      v[std::min(n - 1, static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n))) - 1)];
  s.max = v.back();
  return s;
}

/// What a variant changes relative to the paper (defaults = the paper's protocol).
struct StreamOptions {
  std::string name = "ogpoe";
  double lambda = 3.5;
  int batch = 100;
  int init = 100;              ///< N_init > M samples for the first expert
  int kmax = 0;                ///< 0: kMaxExperts
  std::vector<int> joints{0};  ///< 0-based torque indices, R of them
  ogpoe::DpMeansRule rule = ogpoe::DpMeansRule::Radius;
  bool ell_bound_from_lambda = true;  ///< the paper: l <= 2 lambda
  double log_prior_std = 0.0;
  int max_iterations = -1;  ///< -1: library default
  /// > 0: start every expert at this lengthscale (sf2 1, sn2 0.01, standardised units) instead of
  /// the library's automatic start (l = lambda, which is useless for lambda = infinity).
  double initial_lengthscale = 0.0;
  bool freeze_inducing = false;
  /// Fuse only the n experts nearest the query (OgpoeConfig::fusion_nearest; 0: all, the paper).
  int fusion_nearest = 0;
  /// Given starting hyperparameters (standardised units), e.g. an exact-GP fit on a calibration
  /// stretch; empty log_ell: the library's automatic start (or initial_lengthscale).
  std::vector<double> hyper_log_ell;
  double hyper_log_sf2 = 0.0, hyper_log_sn2 = -4.6;
  bool freeze_hyper = false;  ///< ExpertFitOptions::freeze_hyperparameters
  /// OgpoeConfig::shared_hyper_after_samples / frozen_max_iterations (0: the paper).
  long shared_hyper_after = 0;
  /// > 0: ExpertFitOptions upper bounds (standardised units; library defaults 1e2, 1e1, inf).
  double signal_variance_upper = 0.0, noise_variance_upper = 0.0, lengthscale_upper = 0.0;
  int frozen_iterations = 0;
  bool prequential = true;
  bool all_fusions = true;
  /// Also score gPoE and rBCM fused over only the n nearest experts, for each n here (the same
  /// trained model: fusion does not affect training). Named "gpoe@n", "rbcm@n".
  std::vector<int> nearest_scores;
  double jitter = 0.0;               ///< > 0: ExpertFitOptions::jitter_relative
  double inducing_margin = 0.0;      ///< > 0: ExpertFitOptions::inducing_margin
  double lambda_lengthscales = 0.0;  ///< OgpoeConfig::lambda_lengthscales
  bool grow_radius = false;          ///< OgpoeConfig::capacity_policy = GrowRadius
  bool reservoir = false;            ///< OgpoeConfig::shared_hyper_from_reservoir
  int reservoir_refits = -1;         ///< OgpoeConfig::reservoir_refits
  int reservoir_evals = 40;          ///< OgpoeConfig::reservoir_fit_evaluations
  int reservoir_rows = 100;          ///< OgpoeConfig::reservoir_rows
  bool reservoir_deferred = false;   ///< OgpoeConfig::reservoir_fit_deferred
  bool reservoir_retrain = false;    ///< OgpoeConfig::reservoir_retrain
  bool global_expert = false;        ///< OgpoeConfig::global_expert
  double global_gate = 0.25;         ///< OgpoeConfig::global_gate
  /// OgpoeConfig::global_rebuild_samples (its default, W / 4)
  long global_rebuild = ogpoe::OgpoeConfig<kInputs, 1>{}.global_rebuild_samples;
  double novelty = 0.0;           ///< OgpoeConfig::novelty_variance
  bool optimize_inducing = true;  ///< ExpertFitOptions::optimize_inducing
};

/// Issue 14's `robust` configuration (docs/results/robots.md): the shared variant with lambda
/// 1.5, the grow-radius capacity policy and novelty splits at 0.1. ogpoe-stream --config robust
/// (sim/stream/stream_io.cpp) sets the same values.
inline StreamOptions robust_options(double lambda = 1.5) {
  StreamOptions o;
  o.name = "robust";
  o.lambda = lambda;
  o.shared_hyper_after = 1000;
  o.fusion_nearest = 3;
  o.grow_radius = true;
  o.novelty = 0.1;
  return o;
}

/// Issue 14's `reservoir` configuration (docs/results/robots.md): `robust` whose shared theta comes
/// only from exact fits on a 400-row reservoir of the stream (l <= 2 lambda, at 1,000 samples and
/// each doubling), deferred off the update path, and closed-form expert updates (no L-BFGS-B).
inline StreamOptions reservoir_options(double lambda = 1.5) {
  StreamOptions o = robust_options(lambda);
  o.name = "reservoir";
  o.reservoir = true;
  o.reservoir_rows = 400;
  o.reservoir_deferred = true;
  o.max_iterations = 0;
  return o;
}

/// The default configuration (OgpoeConfig's defaults; ogpoe-stream without --config): `reservoir`
/// with the experts retrained while the reservoir holds the whole stream and the warm-up
/// min(50 D, 1000) samples, which is 1,000 at the 21 inputs here, so on these streams it learns
/// exactly as `reservoir` does (the reservoir holds 400 rows, fewer than the 1,000 samples of the
/// first fit, so no retraining happens), plus the global expert (docs/model.md).
inline StreamOptions default_options() {
  StreamOptions o = reservoir_options(1.5);
  o.name = "default";
  o.reservoir_retrain = true;
  o.shared_hyper_after = ogpoe::OgpoeConfig<kInputs, 1>::kDefaultWarmUp;
  o.global_expert = true;
  return o;
}

struct Scores {
  std::vector<double> rmse_all, nmse_all, rmse_held, nmse_held;
  /// Negative log predictive density per test row (nats, data units; empty without variances).
  std::vector<double> nlpd_all, nlpd_held;
};

/// Scores predictions P (R x n_test, data units) against the test targets of `joints`.
inline Scores score(const DataSet& ds, const std::vector<int>& joints, const std::vector<double>& P,
                    const std::vector<double>* V = nullptr) {
  const auto R = joints.size();
  Scores s;
  for (std::size_t r = 0; r < R; ++r) {
    const int c = kInputs + joints[r];
    double sa = 0, sh = 0, ma = 0, mh = 0;
    int nh = 0;
    for (int i = 0; i < ds.test.n; ++i) {
      ma += ds.test.row(i)[c];
      if (ds.held_out[static_cast<std::size_t>(i)]) {
        mh += ds.test.row(i)[c];
        ++nh;
      }
    }
    ma /= ds.test.n;
    mh /= std::max(1, nh);
    double va = 0, vh = 0;
    for (int i = 0; i < ds.test.n; ++i) {
      const double y = ds.test.row(i)[c];
      const double e = P[static_cast<std::size_t>(i) * R + r] - y;
      sa += e * e;
      va += (y - ma) * (y - ma);
      if (ds.held_out[static_cast<std::size_t>(i)]) {
        sh += e * e;
        vh += (y - mh) * (y - mh);
      }
    }
    if (V != nullptr) {
      // N(y; mu, v) with v the predictive variance (latent + noise) of output r.
      double la = 0.0, lh = 0.0;
      for (int i = 0; i < ds.test.n; ++i) {
        const auto k = static_cast<std::size_t>(i) * R + r;
        const double v = (*V)[k], e = P[k] - ds.test.row(i)[c];
        const double l = 0.5 * (std::log(2.0 * M_PI * v) + e * e / v);
        la += l;
        if (ds.held_out[static_cast<std::size_t>(i)]) lh += l;
      }
      s.nlpd_all.push_back(la / ds.test.n);
      s.nlpd_held.push_back(nh ? lh / nh : 0.0);
    }
    s.rmse_all.push_back(std::sqrt(sa / ds.test.n));
    s.nmse_all.push_back(sa / va);
    s.rmse_held.push_back(nh ? std::sqrt(sh / nh) : 0.0);
    s.nmse_held.push_back(vh > 0 ? sh / vh : 0.0);
  }
  return s;
}

struct StreamResult {
  StreamOptions opt;
  int M = 0;
  int K = 0;
  long capacity_hits = 0, failed_updates = 0;
  double train_seconds = 0;
  /// CPU time of the training (process CPU clock: robust to other processes sharing the cores).
  double train_cpu_seconds = 0;
  Summary3 update_ms, predict_us;
  /// The same updates in thread CPU time (CLOCK_THREAD_CPUTIME_ID): immune to the process being
  /// descheduled or paused, which the wall-clock figures are not.
  Summary3 update_cpu_ms;
  Summary3 experts_updated;  ///< experts updated per batch (what makes a batch expensive)
  /// Deferred reservoir fits (OgpoeConfig::reservoir_fit_deferred), thread CPU ms each: run after
  /// the batch that requested them and adopted before the next, outside update_ms (a robot runs
  /// them on another thread).
  Summary3 fit_cpu_ms;
  int fits = 0;
  std::size_t model_bytes = 0;
  std::vector<std::pair<std::string, Scores>> fusion_scores;  ///< first: the configured rule
  std::vector<double> preq_rmse, preq_nmse;  ///< over every training row after the first batch
  std::vector<int> k_trace;                  ///< K after each batch
  /// Per expert: log sf2, log l_1..l_D, log sn2, samples seen (diagnostics: theta per expert).
  std::vector<std::vector<double>> theta;
  /// The global expert's at the end (same layout, last: its inducing count); empty without one.
  std::vector<double> global_theta;
};

template <int M, int R>
StreamResult run_stream(const DataSet& ds, const StreamOptions& o) {
  using Model = ogpoe::OgpoeModel<kInputs, M, R, kMaxExperts, kMaxBatch>;
  using clock = std::chrono::steady_clock;
  StreamResult res;
  res.opt = o;
  res.M = M;
  std::vector<double> mean, sd;
  column_stats(ds.train, mean, sd);  // the paper's protocol: whole-training-set statistics
  const int n = ds.train.n;
  std::vector<double> X(static_cast<std::size_t>(n) * kInputs), Y(static_cast<std::size_t>(n) * R);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < kInputs; ++d)
      X[static_cast<std::size_t>(i * kInputs + d)] = ds.train.row(i)[d];
    for (int r = 0; r < R; ++r) {
      const auto c = static_cast<std::size_t>(kInputs + o.joints[static_cast<std::size_t>(r)]);
      Y[static_cast<std::size_t>(i * R + r)] = (ds.train.row(i)[c] - mean[c]) / sd[c];
    }
  }
  auto model = std::make_unique<Model>();
  res.model_bytes = sizeof(Model);
  // The reservoir fit's workspace, only when the variant fits theta on a reservoir.
  std::unique_ptr<typename Model::HyperFit> hyper_fit;
  if (o.reservoir) {
    hyper_fit = std::make_unique<typename Model::HyperFit>();
    model->attach_hyper_fit(hyper_fit.get());
    res.model_bytes += sizeof(typename Model::HyperFit);
  }
  typename Model::Config cfg = Model::Config::paper();
  cfg.lambda = o.lambda;
  cfg.rule = o.rule;
  cfg.fusion = ogpoe::FusionRule::GPoE;
  for (int d = 0; d < kInputs; ++d) {
    cfg.input_offset(d) = mean[static_cast<std::size_t>(d)];
    cfg.input_scale(d) = sd[static_cast<std::size_t>(d)];
  }
  cfg.max_experts = o.kmax;
  cfg.lengthscale_bound_from_lambda = o.ell_bound_from_lambda;
  cfg.fit.log_prior_std = o.log_prior_std;
  cfg.fit.freeze_inducing = o.freeze_inducing;
  if (o.max_iterations >= 0) cfg.fit.max_iterations = o.max_iterations;
  if (o.initial_lengthscale > 0.0) {
    cfg.auto_initial_hyperparameters = false;
    cfg.initial_hyper.kernel.log_sf2 = 0.0;
    cfg.initial_hyper.kernel.log_ell.setConstant(std::log(o.initial_lengthscale));
    cfg.initial_hyper.log_sn2 = std::log(0.01);
  }
  if (o.hyper_log_ell.size() == static_cast<std::size_t>(kInputs)) {
    cfg.auto_initial_hyperparameters = false;
    cfg.initial_hyper.kernel.log_sf2 = o.hyper_log_sf2;
    for (int d = 0; d < kInputs; ++d)
      cfg.initial_hyper.kernel.log_ell(d) = o.hyper_log_ell[static_cast<std::size_t>(d)];
    cfg.initial_hyper.log_sn2 = o.hyper_log_sn2;
    // Keep the given point inside the box the fit allows (the l <= 2 lambda cap may not).
    if (o.freeze_hyper) cfg.lengthscale_bound_from_lambda = false;
  }
  cfg.fit.freeze_hyperparameters = o.freeze_hyper;
  if (o.signal_variance_upper > 0.0) cfg.fit.signal_variance_upper = o.signal_variance_upper;
  if (o.noise_variance_upper > 0.0) cfg.fit.noise_variance_upper = o.noise_variance_upper;
  if (o.lengthscale_upper > 0.0) cfg.fit.lengthscale_upper = o.lengthscale_upper;
  cfg.fusion_nearest = o.fusion_nearest;
  cfg.shared_hyper_after_samples = o.shared_hyper_after;
  cfg.frozen_max_iterations = o.frozen_iterations;
  if (o.jitter > 0.0) cfg.fit.jitter_relative = o.jitter;
  cfg.lambda_lengthscales = o.lambda_lengthscales;
  if (o.grow_radius) cfg.capacity_policy = ogpoe::CapacityPolicy::GrowRadius;
  cfg.shared_hyper_from_reservoir = o.reservoir;
  cfg.reservoir_refits = o.reservoir_refits;
  cfg.reservoir_fit_evaluations = o.reservoir_evals;
  cfg.reservoir_rows = o.reservoir_rows;
  cfg.reservoir_fit_deferred = o.reservoir_deferred;
  cfg.reservoir_retrain = o.reservoir_retrain;
  cfg.global_expert = o.global_expert && o.reservoir;
  cfg.global_gate = o.global_gate;
  cfg.global_rebuild_samples = o.global_rebuild;
  cfg.novelty_variance = o.novelty;
  cfg.fit.optimize_inducing = o.optimize_inducing;
  if (o.inducing_margin > 0.0) cfg.fit.inducing_margin = o.inducing_margin;
  if (model->configure(cfg) != ogpoe::Status::Ok) {
    std::fprintf(stderr, "sarcos: variant '%s': the model rejected its configuration\n",
                 o.name.c_str());
    std::abort();
  }

  // A prediction (standardised units; variance: latent + noise) back in data units.
  auto to_data = [&](const auto& pmean, double variance, double* out, double* var) {
    for (int r = 0; r < R; ++r) {
      const auto c = static_cast<std::size_t>(kInputs + o.joints[static_cast<std::size_t>(r)]);
      out[r] = pmean(r) * sd[c] + mean[c];
      if (var != nullptr) var[r] = variance * sd[c] * sd[c];
    }
  };
  auto predict_data = [&](const double* x, ogpoe::FusionRule rule, double* out,
                          double* var = nullptr) {
    const auto p = model->predict(x, rule);
    to_data(p.mean, p.variance(), out, var);
  };

  std::vector<double> upd, upd_cpu, nupd, fit_cpu;
  auto thread_ms = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
  };
  std::vector<double> pse(R, 0.0), psum(R, 0.0), psq(R, 0.0);
  long pn = 0;
  const auto t0 = clock::now();
  double preq_seconds = 0;
  int pos = 0;
  while (pos < n) {
    const int b = std::min(pos == 0 ? o.init : o.batch, n - pos);
    if (o.prequential && pos > 0) {
      // Predict-then-train: what a controller sees (excluded from the training time).
      const auto ps = clock::now();
      double out[R];
      for (int i = pos; i < pos + b; ++i) {
        predict_data(&X[static_cast<std::size_t>(i * kInputs)], ogpoe::FusionRule::GPoE, out);
        for (int r = 0; r < R; ++r) {
          const auto c = static_cast<std::size_t>(kInputs + o.joints[static_cast<std::size_t>(r)]);
          const double y = ds.train.row(i)[c];
          pse[static_cast<std::size_t>(r)] += (out[r] - y) * (out[r] - y);
          psum[static_cast<std::size_t>(r)] += y;
          psq[static_cast<std::size_t>(r)] += y * y;
        }
        ++pn;
      }
      preq_seconds += std::chrono::duration<double>(clock::now() - ps).count();
    }
    ogpoe::BatchReport rep;
    const auto s = clock::now();
    const std::clock_t c0 = std::clock();
    const double tc0 = thread_ms();
    model->add_batch(&X[static_cast<std::size_t>(pos * kInputs)],
                     &Y[static_cast<std::size_t>(pos * R)], b, &rep);
    res.train_cpu_seconds += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    upd.push_back(std::chrono::duration<double, std::milli>(clock::now() - s).count());
    upd_cpu.push_back(thread_ms() - tc0);
    if (rep.hyper_fit_requested) {
      const std::clock_t f0 = std::clock();
      const double tf0 = thread_ms();
      hyper_fit->run();
      model->adopt_hyper_fit();  // a failed fit counts in the model's failed_updates()
      fit_cpu.push_back(thread_ms() - tf0);
      res.train_cpu_seconds += static_cast<double>(std::clock() - f0) / CLOCKS_PER_SEC;
    }
    nupd.push_back(static_cast<double>(rep.experts_updated));
    res.k_trace.push_back(model->experts());
    pos += b;
  }
  res.train_seconds = std::chrono::duration<double>(clock::now() - t0).count() - preq_seconds;
  res.update_ms = summarize3(upd);
  res.update_cpu_ms = summarize3(upd_cpu);
  res.experts_updated = summarize3(nupd);
  res.fits = static_cast<int>(fit_cpu.size());
  if (!fit_cpu.empty()) res.fit_cpu_ms = summarize3(fit_cpu);
  res.K = model->experts();
  res.capacity_hits = model->capacity_hits();
  res.failed_updates = model->failed_updates();
  for (int k = 0; k < model->experts(); ++k) {
    const auto& h = model->expert(k).hyper;
    std::vector<double> t{h.kernel.log_sf2};
    for (int d = 0; d < kInputs; ++d) t.push_back(h.kernel.log_ell(d));
    t.push_back(h.log_sn2);
    t.push_back(static_cast<double>(model->expert(k).samples_seen));
    res.theta.push_back(t);
  }
  for (int r = 0; r < R; ++r) {
    const auto ur = static_cast<std::size_t>(r);
    const double mu = psum[ur] / std::max(1L, pn);
    const double var = psq[ur] / std::max(1L, pn) - mu * mu;
    res.preq_rmse.push_back(std::sqrt(pse[ur] / std::max(1L, pn)));
    res.preq_nmse.push_back(var > 0 ? pse[ur] / std::max(1L, pn) / var : 0.0);
  }

  std::vector<ogpoe::FusionRule> rules{ogpoe::FusionRule::GPoE};
  if (o.all_fusions)
    for (auto f : {ogpoe::FusionRule::NLE, ogpoe::FusionRule::PoE, ogpoe::FusionRule::BCM,
                   ogpoe::FusionRule::RBCM, ogpoe::FusionRule::MoE})
      rules.push_back(f);
  std::vector<double> P(static_cast<std::size_t>(ds.test.n) * R), V(P.size()), pus;
  for (auto rule : rules) {
    for (int i = 0; i < ds.test.n; ++i) {
      double x[kInputs];
      for (int d = 0; d < kInputs; ++d) x[d] = ds.test.row(i)[d];
      const auto s = clock::now();
      predict_data(x, rule, &P[static_cast<std::size_t>(i) * R],
                   &V[static_cast<std::size_t>(i) * R]);
      if (rule == ogpoe::FusionRule::GPoE)
        pus.push_back(std::chrono::duration<double, std::micro>(clock::now() - s).count());
    }
    // With a configured fusion_nearest every rule but NLE fuses only those experts: "gpoe@3".
    std::string fname = ogpoe::to_string(rule);
    if (o.fusion_nearest > 0 && rule != ogpoe::FusionRule::NLE)
      fname += "@" + std::to_string(o.fusion_nearest);
    res.fusion_scores.emplace_back(fname, score(ds, o.joints, P, &V));
  }
  res.predict_us = summarize3(pus);
  if (model->global_expert().active()) {
    // Diagnostics: the global expert alone (docs/results/robots.md), and its theta.
    const auto& g = model->global_expert();
    for (int i = 0; i < ds.test.n; ++i) {
      double x[kInputs];
      for (int d = 0; d < kInputs; ++d) x[d] = ds.test.row(i)[d];
      const auto p = model->predict_global(x);
      to_data(p.mean, p.latent_variance + p.noise_variance, &P[static_cast<std::size_t>(i) * R],
              &V[static_cast<std::size_t>(i) * R]);
    }
    res.fusion_scores.emplace_back("global-only", score(ds, o.joints, P, &V));
    res.global_theta.push_back(g.log_sf2);
    for (int d = 0; d < kInputs; ++d) res.global_theta.push_back(g.log_ell[d]);
    res.global_theta.push_back(g.log_sn2);
    res.global_theta.push_back(static_cast<double>(g.count));
  }
  for (int nn : o.nearest_scores) {
    model->set_fusion_nearest(nn);
    for (auto rule : {ogpoe::FusionRule::GPoE, ogpoe::FusionRule::RBCM}) {
      for (int i = 0; i < ds.test.n; ++i) {
        double x[kInputs];
        for (int d = 0; d < kInputs; ++d) x[d] = ds.test.row(i)[d];
        predict_data(x, rule, &P[static_cast<std::size_t>(i) * R]);
      }
      res.fusion_scores.emplace_back(std::string(ogpoe::to_string(rule)) + "@" + std::to_string(nn),
                                     score(ds, o.joints, P));
    }
  }
  model->set_fusion_nearest(o.fusion_nearest);
  return res;
}

}  // namespace sarcos
