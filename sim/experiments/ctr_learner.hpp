// The runtime's Learner for the CTR experiments (runtime/include/ogpoe/runtime/learner.hpp): the
// learned model (OGPoE with a data-driven prior mean) and the hybrid model (OGPoE on the residual
// of the Cosserat model) trained side by side on the same samples, so both are compared on the
// same run, as in the paper.
//
// Threads. add_batch / export_snapshot run on the training worker; the snapshot is read by the
// RT loop only. Both mean functions carry state, so nothing mutable is shared across threads:
//  - the hybrid mean's CosseratModel keeps a warm start: the worker evaluates its own instance
//    (worker_mean_), and export_snapshot points the snapshot's mean at the RT loop's instance
//    (given at construction, used by the RT thread only);
//  - the learned mean's parameters are copied into the snapshot and its context points at that
//    copy, inside the triple-buffer slot (slots never move).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <vector>

#include "ctr_models.hpp"
#include "data_mean.hpp"

namespace ogpoe::ctr::experiments {

class CtrLearner {
 public:
  static constexpr int kInputDim = 6;
  static constexpr int kOutputDim = 3;
  static constexpr int kMaxBatch = experiments::kMaxBatch;  ///< both models' batch capacity

  struct Snapshot {
    Model::Snapshot learned;
    Model::Snapshot hybrid;
    MeanParams learned_mean;
    long samples;                ///< samples handed to add_batch when this snapshot was exported
    bool serve_learned = false;  ///< predict() answers with the learned model instead
    /// The runtime's interface: the hybrid model (the one a controller would use), or the
    /// learned one if set_serve_learned(true).
    bool predict(const double* x, double* mean, double* variance) const noexcept {
      return serve_learned ? learned.predict(x, mean, variance) : hybrid.predict(x, mean, variance);
    }
  };

  /// Per-update durations [ms] (wall = CLOCK_MONOTONIC, cpu = CLOCK_THREAD_CPUTIME_ID).
  struct UpdateTimes {
    std::vector<double> learned_wall, learned_cpu, hybrid_wall, hybrid_cpu;
  };

  /// `offset`: the input offset (start configuration). `rt_mean`: the RT loop's Cosserat mean
  /// (its own CosseratModel). `max_updates`: capacity of the timing records (reserved now, so
  /// add_batch never allocates).
  CtrLearner(const ExperimentOptions& o, const JointVector& offset, const RobotDesign& design,
             CosseratMean* rt_mean, std::size_t max_updates)
      : learned_(std::make_unique<Model>()),
        hybrid_(std::make_unique<Model>()),
        worker_solver_(design),
        rt_mean_(rt_mean),
        learned_config_(model_config(o, offset, o.learned_fit)),
        fitter_(o.learned_mean, offset.data(), learned_config_.input_scale.data()) {
    worker_mean_.model = &worker_solver_;
    learned_fit_ = attach_fit_workspace(o, *learned_);
    hybrid_fit_ = attach_fit_workspace(o, *hybrid_);
    Model::Config hc = model_config(o, offset, o.hybrid_fit);
    hc.mean_function.fn = &CosseratMean::evaluate;
    hc.mean_function.context = &worker_mean_;
    hc.snapshot_mean_function.fn = &CosseratMean::evaluate;  // the RT loop's own solver
    hc.snapshot_mean_function.context = rt_mean_;
    hybrid_->configure(hc);
    for (auto* v :
         {&times_.learned_wall, &times_.learned_cpu, &times_.hybrid_wall, &times_.hybrid_cpu})
      v->reserve(max_updates);
  }

  /// The first batch fits the learned model's prior mean (then frozen: see data_mean.hpp) and
  /// initialises both models; later batches update both. Ok if both learned; PartialUpdate if
  /// either changed but not both fully (publish it); otherwise the first failure (nothing
  /// changed). Each model keeps its previous state on failure; failures are counted per model.
  Status add_batch(const double* X, const double* Y, int n) noexcept {
    samples_ += n;
    if (learned_->experts() == 0 && !configured_) {
      fitter_.add(X, Y, n);
      fitter_.refit();
      mean_params_ = fitter_.params();
      learned_config_.mean_function.fn = &MeanParams::evaluate;
      learned_config_.mean_function.context = &mean_params_;
      learned_->configure(learned_config_);
      configured_ = true;
    }
    const bool first = learned_->experts() == 0;
    double w0 = now_ms(CLOCK_MONOTONIC), c0 = now_ms(CLOCK_THREAD_CPUTIME_ID);
    const Status sl = learned_->add_batch(X, Y, n);
    double w1 = now_ms(CLOCK_MONOTONIC), c1 = now_ms(CLOCK_THREAD_CPUTIME_ID);
    BatchReport hrep;
    const Status sh = hybrid_->add_batch(X, Y, n, &hrep);
    const double w2 = now_ms(CLOCK_MONOTONIC), c2 = now_ms(CLOCK_THREAD_CPUTIME_ID);
    if (sl != Status::Ok) ++learned_failures_;
    if (sh != Status::Ok) ++hybrid_failures_;
    if (first) {
      init_update_ms_ = w2 - w0;
    } else if (times_.learned_wall.size() < times_.learned_wall.capacity()) {
      times_.learned_wall.push_back(w1 - w0);
      times_.learned_cpu.push_back(c1 - c0);
      times_.hybrid_wall.push_back(w2 - w1);
      times_.hybrid_cpu.push_back(c2 - c1);
    }
    if (trace_) trace(hrep);
    // Either model may fail alone; the other's update must still be published.
    if (sl == Status::Ok && sh == Status::Ok) return Status::Ok;
    if (model_changed(sl) || model_changed(sh)) return Status::PartialUpdate;
    return sl != Status::Ok ? sl : sh;
  }

  void export_snapshot(Snapshot& s) const noexcept {
    learned_->export_snapshot(s.learned);
    hybrid_->export_snapshot(s.hybrid);
    s.learned_mean = mean_params_;
    s.learned.mean_function.context = &s.learned_mean;
    s.samples = samples_;
    s.serve_learned = serve_learned_;
  }
  /// Which model the snapshots' predict() serves (init-only; ogpoe-robot's predict_model).
  void set_serve_learned(bool on) noexcept { serve_learned_ = on; }

  // Checkpoints: both models back to back, each prefixed by its size, then the learned model's
  // prior mean (the models do not serialise their mean functions).
  std::size_t serialized_size() const noexcept {
    return 2 * sizeof(std::uint64_t) + learned_->serialized_size() + hybrid_->serialized_size() +
           sizeof(MeanParams);
  }
  std::size_t serialize(std::uint8_t* buf, std::size_t cap) const noexcept {
    if (buf == nullptr || cap < serialized_size()) return 0;
    std::size_t pos = 0;
    for (const Model* m : {learned_.get(), hybrid_.get()}) {
      const std::uint64_t n = m->serialized_size();
      std::memcpy(buf + pos, &n, sizeof n);
      pos += sizeof n;
      if (m->serialize(buf + pos, cap - pos) != n) return 0;
      pos += n;
    }
    std::memcpy(buf + pos, &mean_params_, sizeof mean_params_);
    return pos + sizeof mean_params_;
  }
  /// All-or-nothing across both models: both parts are validated on scratch models first.
  Status deserialize(const std::uint8_t* buf, std::size_t size) noexcept {
    std::size_t pos = 0;
    std::size_t part[2][2] = {};
    for (auto& p : part) {
      std::uint64_t n = 0;
      if (buf == nullptr || size - pos < sizeof n) return Status::CorruptData;
      std::memcpy(&n, buf + pos, sizeof n);
      pos += sizeof n;
      if (n > size - pos) return Status::CorruptData;
      p[0] = pos;
      p[1] = static_cast<std::size_t>(n);
      pos += static_cast<std::size_t>(n);
    }
    if (size - pos != sizeof(MeanParams)) return Status::CorruptData;
    auto check = std::make_unique<Model>();
    check->attach_hyper_fit(learned_fit_.get());  // used one at a time; null: the paper's
    for (auto& p : part) {
      check->configure(learned_config_);
      const Status st = check->deserialize(buf + p[0], p[1]);
      if (st != Status::Ok) return st;
    }
    std::memcpy(&mean_params_, buf + pos, sizeof mean_params_);
    learned_config_.mean_function.fn = &MeanParams::evaluate;
    learned_config_.mean_function.context = &mean_params_;
    learned_->set_mean_function(learned_config_.mean_function);
    learned_->deserialize(buf + part[0][0], part[0][1]);
    hybrid_->deserialize(buf + part[1][0], part[1][1]);
    configured_ = true;
    return Status::Ok;
  }

  int experts() const noexcept { return learned_->experts(); }
  const Model& learned() const noexcept { return *learned_; }
  const Model& hybrid() const noexcept { return *hybrid_; }
  const UpdateTimes& update_times() const noexcept { return times_; }
  double init_update_ms() const noexcept { return init_update_ms_; }
  long learned_failures() const noexcept { return learned_failures_; }
  long hybrid_failures() const noexcept { return hybrid_failures_; }
  long mean_solve_failures() const noexcept { return worker_mean_.failures; }

 private:
  // OGPOE_CTR_TRACE: each model's first expert after every update (diagnosis only).
  void trace(const BatchReport& r) const noexcept {
    std::printf("trace %ld it %d", samples_, r.iterations);
    for (const Model* m : {learned_.get(), hybrid_.get()}) {
      const auto& h = m->expert(0).hyper;
      std::printf(" | %c K %d sf2 %.4g sn2 %.4g ell", m == learned_.get() ? 'L' : 'H', m->experts(),
                  std::exp(h.kernel.log_sf2), std::exp(h.log_sn2));
      for (int d = 0; d < 6; ++d) std::printf(" %.3g", std::exp(h.kernel.log_ell(d)));
    }
    std::printf("\n");
  }

  static double now_ms(clockid_t id) noexcept {
    timespec ts{};
    clock_gettime(id, &ts);
    return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
  }

  std::unique_ptr<Model> learned_, hybrid_;
  std::unique_ptr<Model::HyperFit> learned_fit_, hybrid_fit_;  ///< the default's fits only
  CosseratModel worker_solver_;
  CosseratMean worker_mean_;
  CosseratMean* rt_mean_;
  Model::Config learned_config_;
  MeanFitter fitter_;
  MeanParams mean_params_;
  bool configured_ = false;
  bool serve_learned_ = false;
  bool trace_ = std::getenv("OGPOE_CTR_TRACE") != nullptr;
  long samples_ = 0;
  UpdateTimes times_;
  double init_update_ms_ = 0;
  long learned_failures_ = 0, hybrid_failures_ = 0;
};

}  // namespace ogpoe::ctr::experiments
