// ogpoe-stream's learning and evaluation loop for one compile-time shape (D, M, R).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "ogpoe/ogpoe_model.hpp"
#include "stream_io.hpp"

// The model shape of every built (D, M, R): the capacities of the shapes lib/ precompiles
// (OGPOE_LIB_SHAPES), so that a shape compiled there is linked, not compiled again.
inline constexpr int kStreamMaxExperts = 512;
inline constexpr int kStreamDefaultExperts = 256;  ///< the run-time cap without --kmax
constexpr int stream_max_batch(int) {
  return 200;
}

inline ogpoe::FusionRule parse_fusion(const std::string& s) {
  if (s == "nle") return ogpoe::FusionRule::NLE;
  if (s == "poe") return ogpoe::FusionRule::PoE;
  if (s == "bcm") return ogpoe::FusionRule::BCM;
  if (s == "rbcm") return ogpoe::FusionRule::RBCM;
  if (s == "moe") return ogpoe::FusionRule::MoE;
  return ogpoe::FusionRule::GPoE;
}

template <int D, int M, int R>
int run_stream(const StreamArgs& a, const StreamData& data) {
  constexpr int kB = stream_max_batch(M);
  using Model = ogpoe::OgpoeModel<D, M, R, kStreamMaxExperts, kB>;
  using clock = std::chrono::steady_clock;
  if (a.batch > kB || a.init > kB) {
    std::fprintf(stderr, "ogpoe-stream: --batch and --init must be <= %d for M = %d (got %d, %d)\n",
                 kB, M, a.batch, a.init);
    return 2;
  }
  if (a.kmax > kStreamMaxExperts) {
    std::fprintf(stderr, "ogpoe-stream: --kmax %d exceeds the built-in capacity %d\n", a.kmax,
                 kStreamMaxExperts);
    return 2;
  }
  const int n = data.n_train;
  // Scaling (--standardize): mean and standard deviation of the whole training file.
  Eigen::Matrix<double, D, 1> x_mean = Eigen::Matrix<double, D, 1>::Zero();
  Eigen::Matrix<double, D, 1> x_std = Eigen::Matrix<double, D, 1>::Ones();
  Eigen::Matrix<double, R, 1> y_mean = Eigen::Matrix<double, R, 1>::Zero();
  Eigen::Matrix<double, R, 1> y_std = Eigen::Matrix<double, R, 1>::Ones();
  Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>> Xtr(data.train_x.data(), D, n);
  Eigen::Map<const Eigen::Matrix<double, R, Eigen::Dynamic>> Ytr(data.train_y.data(), R, n);
  if (a.standardize) {
    x_mean = Xtr.rowwise().mean();
    y_mean = Ytr.rowwise().mean();
    for (int d = 0; d < D; ++d) {
      const double v = (Xtr.row(d).array() - x_mean(d)).square().sum() / std::max(1, n - 1);
      x_std(d) = v > 0.0 ? std::sqrt(v) : 1.0;
    }
    for (int r = 0; r < R; ++r) {
      const double v = (Ytr.row(r).array() - y_mean(r)).square().sum() / std::max(1, n - 1);
      y_std(r) = v > 0.0 ? std::sqrt(v) : 1.0;
    }
  }
  // Targets are scaled by the tool; inputs by the model's fixed offset/scale.
  std::vector<double> ys(data.train_y.size());
  for (int i = 0; i < n; ++i)
    for (int r = 0; r < R; ++r)
      ys[static_cast<std::size_t>(i * R + r)] = (Ytr(r, i) - y_mean(r)) / y_std(r);
  const double out_scale2 = y_std.array().square().mean();

  auto model = std::make_unique<Model>();
  typename Model::Config cfg = Model::Config::paper();
  cfg.lambda = a.lambda;
  cfg.fusion = parse_fusion(a.fusion);
  cfg.input_offset = x_mean;
  cfg.input_scale = x_std;
  cfg.max_experts = a.kmax > 0 ? a.kmax : kStreamDefaultExperts;
  if (a.max_iter >= 0) cfg.fit.max_iterations = a.max_iter;
  if (a.max_evals > 0) cfg.fit.max_evaluations = a.max_evals;
  if (a.jitter >= 0.0) cfg.fit.jitter_relative = a.jitter;
  cfg.fit.forgetting = a.forgetting;
  cfg.fit.optimize_inducing = !a.greedy_z;
  cfg.shared_hyper_after_samples = a.shared_after;
  cfg.frozen_max_iterations = a.frozen_iter;
  if (a.grow_radius) cfg.capacity_policy = ogpoe::CapacityPolicy::GrowRadius;
  cfg.lambda_lengthscales = a.lambda_lengthscales;
  cfg.shared_hyper_from_reservoir = a.hyper_from_reservoir;
  cfg.reservoir_rows = a.reservoir_rows;
  cfg.reservoir_fit_deferred = a.defer_fit;
  cfg.reservoir_retrain = a.retrain;
  cfg.fit.log_prior_std = a.prior_std;
  cfg.global_expert = a.global == 1;
  cfg.global_gate = a.global_gate;
  cfg.global_rebuild_samples = a.global_rebuild;
  std::unique_ptr<typename Model::HyperFit> hyper_fit;  // the reservoir fit's workspace
  if (a.hyper_from_reservoir) {
    hyper_fit = std::make_unique<typename Model::HyperFit>();
    model->attach_hyper_fit(hyper_fit.get());
  }
  cfg.novelty_variance = a.novelty;
  cfg.fusion_nearest = a.fusion_nearest;
  cfg.fit.freeze_inducing = a.freeze_z;
  cfg.fit.freeze_hyperparameters = a.freeze_hyper;
  if (!a.hyper.empty()) {
    cfg.auto_initial_hyperparameters = false;
    cfg.initial_hyper.kernel.log_sf2 = std::log(a.hyper[0] / out_scale2);
    for (int d = 0; d < D; ++d)
      cfg.initial_hyper.kernel.log_ell(d) =
          std::log(a.hyper[static_cast<std::size_t>(1 + d)] / x_std(d));
    cfg.initial_hyper.log_sn2 = std::log(a.hyper[static_cast<std::size_t>(D + 1)] / out_scale2);
  }
  if (model->configure(cfg) != ogpoe::Status::Ok) {
    std::fprintf(stderr, "ogpoe-stream: invalid configuration (lambda %g)\n", a.lambda);
    return 2;
  }
  if (!data.inducing.empty() &&
      model->set_initial_inducing(data.inducing.data()) != ogpoe::Status::Ok) {
    std::fprintf(stderr, "ogpoe-stream: --inducing holds a non-finite value\n");
    return 2;
  }

  // Prediction in data units.
  auto predict = [&](const double* x, Eigen::Matrix<double, R, 1>& mean, double* var) {
    const auto p = model->predict(x);
    for (int r = 0; r < R; ++r) {
      mean(r) = p.mean(r) * y_std(r) + y_mean(r);
      var[r] = p.variance() * y_std(r) * y_std(r);
    }
  };

  std::vector<double> update_ms, free_energy;
  // The first expert's hyperparameters (data units: sf2, l_1..l_D, sn2) after the first and the
  // last batch (differential checks, scripts/diffcheck.sh).
  auto expert_hyper = [&](int k) {
    std::vector<double> h;
    if (model->experts() <= k) return h;
    const auto& th = model->expert(k).hyper;
    h.push_back(std::exp(th.kernel.log_sf2) * out_scale2);
    for (int d = 0; d < D; ++d) h.push_back(std::exp(th.kernel.log_ell(d)) * x_std(d));
    h.push_back(std::exp(th.log_sn2) * out_scale2);
    return h;
  };
  auto first_hyper = [&]() { return expert_hyper(0); };
  std::vector<double> hyper_first;
  std::vector<double> preq_se(R, 0.0);
  long preq_count = 0;
  long rejected = 0;
  const auto t0 = clock::now();
  auto last_progress = t0;
  int pos = 0;
  while (pos < n) {
    const int b = pos == 0 ? a.init : std::min(a.batch, n - pos);
    if (a.prequential && pos > 0) {
      for (int i = pos; i < pos + b; ++i) {
        Eigen::Matrix<double, R, 1> mean;
        double var[R];
        predict(&data.train_x[static_cast<std::size_t>(i * D)], mean, var);
        for (int r = 0; r < R; ++r) {
          const double e = mean(r) - Ytr(r, i);
          preq_se[static_cast<std::size_t>(r)] += e * e;
        }
        ++preq_count;
      }
    }
    ogpoe::BatchReport rep;
    const auto s = clock::now();
    const ogpoe::Status st = model->add_batch(&data.train_x[static_cast<std::size_t>(pos * D)],
                                              &ys[static_cast<std::size_t>(pos * R)], b, &rep);
    update_ms.push_back(std::chrono::duration<double, std::milli>(clock::now() - s).count());
    // A deferred reservoir fit (--defer-fit) runs here, outside the update's time, and is adopted
    // before the next batch: deterministic, as a robot's fit thread is not.
    if (rep.hyper_fit_requested && hyper_fit) {
      hyper_fit->run();
      model->adopt_hyper_fit();
    }
    if (st == ogpoe::Status::NonFiniteInput || st == ogpoe::Status::InvalidArgument) ++rejected;
    free_energy.push_back(rep.free_energy);
    if (pos == 0) hyper_first = first_hyper();
    pos += b;
    if (!a.quiet && clock::now() - last_progress > std::chrono::seconds(2)) {
      last_progress = clock::now();
      const double el = std::chrono::duration<double>(last_progress - t0).count();
      std::fprintf(stderr, "ogpoe-stream: %d/%d samples, %.0f samples/s, K=%d, ETA %.0f s\n", pos,
                   n, pos / el, model->experts(), (n - pos) / (pos / el));
    }
  }
  const double train_seconds = std::chrono::duration<double>(clock::now() - t0).count();

  // Evaluation.
  const int nt = data.n_test;
  std::vector<double> se(R, 0.0), ae(R, 0.0), predict_us;
  predict_us.reserve(static_cast<std::size_t>(nt));
  double nlpd = 0.0;
  std::ofstream pred_out;
  if (!a.predictions.empty()) {
    pred_out.open(a.predictions);
    if (!pred_out) {
      std::fprintf(stderr, "ogpoe-stream: cannot write %s\n", a.predictions.c_str());
      return 2;
    }
    // 17 significant digits: every double round-trips, so a file can be compared with an exact
    // GP or another implementation to 1e-8 relative and beyond (the stream default was 6).
    pred_out.precision(17);
  }
  Eigen::Map<const Eigen::Matrix<double, R, Eigen::Dynamic>> Yte(data.test_y.data(), R, nt);
  for (int i = 0; i < nt; ++i) {
    Eigen::Matrix<double, R, 1> mean;
    double var[R];
    const auto s = clock::now();
    predict(&data.test_x[static_cast<std::size_t>(i * D)], mean, var);
    predict_us.push_back(std::chrono::duration<double, std::micro>(clock::now() - s).count());
    for (int r = 0; r < R; ++r) {
      const double e = mean(r) - Yte(r, i);
      se[static_cast<std::size_t>(r)] += e * e;
      ae[static_cast<std::size_t>(r)] += std::fabs(e);
      nlpd += 0.5 * std::log(2.0 * M_PI * var[r]) + e * e / (2.0 * var[r]);
    }
    if (pred_out) {
      for (int r = 0; r < R; ++r) pred_out << (r ? "," : "") << mean(r);
      for (int r = 0; r < R; ++r) pred_out << "," << var[r];
      pred_out << "\n";
    }
  }
  std::vector<double> rmse(R), nmse(R), mae(R), preq(R), expert_fe;
  std::string all_hyper = "[";  // every expert's theta, data units
  for (int k = 0; k < model->experts(); ++k) {
    expert_fe.push_back(model->expert(k).last_free_energy);
    all_hyper += (k ? "," : "") + json_array(expert_hyper(k));
  }
  all_hyper += "]";
  for (int r = 0; r < R; ++r) {
    const auto ur = static_cast<std::size_t>(r);
    const double mu = Yte.row(r).mean();
    const double var = (Yte.row(r).array() - mu).square().mean();
    rmse[ur] = std::sqrt(se[ur] / nt);
    nmse[ur] = se[ur] / nt / var;
    mae[ur] = ae[ur] / nt;
    preq[ur] = preq_count > 0 ? std::sqrt(preq_se[ur] / static_cast<double>(preq_count)) : 0.0;
  }
  std::printf(
      "{\"rmse\":%s,\"nmse\":%s,\"mae\":%s,\"nlpd\":%.8g,\"experts\":%d,\"samples\":%ld,"
      "\"rejected\":%ld,\"capacity_hits\":%ld,\"train_seconds\":%.6g,\"update_ms\":%s,"
      "\"predict_us\":%s,\"free_energy\":%s%s%s,\"seed\":%ld,\"hyper_first\":%s,"
      "\"hyper_last\":%s,\"expert_free_energy\":%s,\"expert_hyper\":%s,\"global_inducing\":%d}\n",
      json_array(rmse).c_str(), json_array(nmse).c_str(), json_array(mae).c_str(),
      nlpd / (static_cast<double>(nt) * R), model->experts(), model->samples(), rejected,
      model->capacity_hits(), train_seconds, json_summary(summarize(update_ms)).c_str(),
      json_summary(summarize(predict_us)).c_str(), json_array(free_energy).c_str(),
      a.prequential ? ",\"prequential_rmse\":" : "", a.prequential ? json_array(preq).c_str() : "",
      a.seed, json_array(hyper_first).c_str(), json_array(first_hyper()).c_str(),
      json_array(expert_fe).c_str(), all_hyper.c_str(), model->global_expert().count);
  return 0;
}
