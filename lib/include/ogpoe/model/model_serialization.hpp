// OgpoeModel's serialisation (part of ogpoe_model.hpp, included at its end): the portable wire
// format of model/wire.hpp. Layout (docs/model.md, "Serialisation"):
//   header   magic, version, D, M, R, K, MaxBatch (u32 each), expert count (i32)
//   scalars  configuration, effective fit options, schedule state, counters
//   clusters per used cluster: its mean (D f64) and sample count (i64)
//   experts  per used expert: theta, Z, P, H, constant, the prediction cache, flags, counters
//   trailer  CRC-32 (u32) of everything before it
// One visitor list serves the writer, the validating dry run and the loading pass, so they
// cannot drift apart; deserialize() writes nothing until the whole blob has been validated.
#pragma once

namespace ogpoe {

// Every field of ExpertFitOptions is listed in visit_fit: a new field changes this size and must
// be added there (and the format version raised).
static_assert(sizeof(ExpertFitOptions) == 112, "ExpertFitOptions changed: update visit_fit");

template <int D, int M, int R, int K, int MaxBatch>
struct OgpoeModel<D, M, R, K, MaxBatch>::WriteVisitor {
  wire::Writer w;
  void f64(double& v, bool = true) noexcept { w.f64(v); }
  void i64(std::int64_t& v, bool = true) noexcept { w.i64(v); }
  void i32(int& v) noexcept { w.i32(v); }
  void flag(bool& v) noexcept { w.flag(v); }
  template <class E>
  void enumeration(E& v, int) noexcept {
    w.u8(static_cast<std::uint8_t>(v));
  }
  template <class Mat>
  void mat(Mat& m) noexcept {
    for (Eigen::Index i = 0; i < m.size(); ++i) w.f64(m.data()[i]);
  }
  /// A count in [0, max] that sizes the fields after it (last_count).
  void bounded_i32(int& v, int) noexcept {
    w.i32(v);
    last_count = v;
  }
  void span(double* data, int n) noexcept {
    for (int i = 0; i < n; ++i) w.f64(data[i]);
  }
  int last_count = 0;
};

/// Reads and validates; stores only when `store` (the dry run of deserialize() reads into
/// nothing, so the model is untouched until every field has passed).
template <int D, int M, int R, int K, int MaxBatch>
struct OgpoeModel<D, M, R, K, MaxBatch>::LoadVisitor {
  wire::Reader r;
  bool store;
  void f64(double& v, bool finite = true) noexcept {
    const double x = r.f64(finite);
    if (store) v = x;
  }
  void i64(std::int64_t& v, bool non_negative = true) noexcept {
    const std::int64_t x = r.i64();
    if (non_negative && x < 0) r.fail();
    if (store) v = x;
  }
  void i32(int& v) noexcept {
    const std::int32_t x = r.i32();
    if (store) v = x;
  }
  void flag(bool& v) noexcept {
    const bool x = r.flag();
    if (store) v = x;
  }
  template <class E>
  void enumeration(E& v, int count) noexcept {
    const int x = r.enumeration(count);
    if (store) v = static_cast<E>(x);
  }
  template <class Mat>
  void mat(Mat& m) noexcept {
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      const double x = r.f64(true);
      if (store) m.data()[i] = x;
    }
  }
  /// A count in [0, max] that sizes the fields after it: remembered also in the dry run, which
  /// stores nothing (last_count).
  void bounded_i32(int& v, int max) noexcept {
    const std::int32_t x = r.i32();
    last_count = x < 0 || x > max ? 0 : x;
    if (x < 0 || x > max) r.fail();
    if (store) v = last_count;
  }
  void span(double* data, int n) noexcept {
    for (int i = 0; i < n; ++i) {
      const double x = r.f64(true);
      if (store) data[i] = x;
    }
  }
  int last_count = 0;
};

template <int D, int M, int R, int K, int MaxBatch>
template <class V>
void OgpoeModel<D, M, R, K, MaxBatch>::visit_fit(V& v, ExpertFitOptions& o) noexcept {
  v.f64(o.lengthscale_lower);
  v.f64(o.lengthscale_upper, false);  // +inf: unbounded
  v.f64(o.signal_variance_lower);
  v.f64(o.signal_variance_upper);
  v.f64(o.noise_variance_lower);
  v.f64(o.noise_variance_upper);
  v.f64(o.log_prior_std);
  v.f64(o.inducing_margin, false);  // +inf: no box
  v.flag(o.freeze_inducing);
  v.flag(o.keep_initial_inducing);
  v.flag(o.freeze_hyperparameters);
  v.f64(o.jitter_relative);
  v.i32(o.max_iterations);
  v.i32(o.max_evaluations);
  v.f64(o.factr);
  v.f64(o.pgtol);
  v.f64(o.forgetting);
  v.flag(o.optimize_inducing);
}

template <int D, int M, int R, int K, int MaxBatch>
template <class V>
void OgpoeModel<D, M, R, K, MaxBatch>::visit_hyper(V& v, GpHyperparameters<D>& h) noexcept {
  v.f64(h.kernel.log_sf2);
  v.mat(h.kernel.log_ell);
  v.f64(h.log_sn2);
}

template <int D, int M, int R, int K, int MaxBatch>
template <class V>
void OgpoeModel<D, M, R, K, MaxBatch>::visit_scalars(V& v, Config& cfg, ExpertFitOptions& fit,
                                                     ExpertFitOptions& frozen,
                                                     GpHyperparameters<D>& shared,
                                                     bool& hyper_frozen,
                                                     Counters& counters) noexcept {
  v.f64(cfg.lambda);
  v.enumeration(cfg.rule, static_cast<int>(DpMeansRule::SquaredDistance) + 1);
  v.enumeration(cfg.fusion, static_cast<int>(FusionRule::MoE) + 1);
  v.mat(cfg.input_offset);
  v.mat(cfg.input_scale);
  visit_fit(v, cfg.fit);
  visit_fit(v, fit);
  v.flag(cfg.lengthscale_bound_from_lambda);
  v.i32(cfg.max_experts);
  v.flag(cfg.auto_initial_hyperparameters);
  visit_hyper(v, cfg.initial_hyper);
  v.i64(cfg.shared_hyper_after_samples);
  v.i32(cfg.frozen_max_iterations);
  v.f64(cfg.lambda_lengthscales);
  v.enumeration(cfg.capacity_policy, static_cast<int>(CapacityPolicy::GrowRadius) + 1);
  v.flag(hyper_frozen);
  visit_fit(v, frozen);
  visit_hyper(v, shared);
  v.i64(counters.capacity_hits);
  v.i64(counters.rejected_batches);
  v.i64(counters.failed_updates);
  v.i64(counters.batches);
  v.i64(counters.samples);
  v.i64(counters.reservoir_seen);
  v.i64(counters.reservoir_fill);
  v.i64(counters.reservoir_rng, false);
  v.i64(counters.next_refit);
  v.flag(cfg.shared_hyper_from_reservoir);
  v.i32(cfg.reservoir_fit_evaluations);
  v.i32(cfg.reservoir_refits);
  v.f64(cfg.novelty_variance);
  v.i64(counters.refits);
  v.i32(cfg.reservoir_rows);
  v.flag(cfg.reservoir_fit_deferred);
  v.i64(counters.fit_outstanding);
  v.flag(cfg.reservoir_retrain);
  v.flag(cfg.global_expert);
  v.f64(cfg.global_gate);
  v.i64(cfg.global_rebuild_samples);
  v.i64(counters.next_global_rebuild);
}

template <int D, int M, int R, int K, int MaxBatch>
template <class V>
void OgpoeModel<D, M, R, K, MaxBatch>::visit_clusters(V& v, int count,
                                                      int reservoir_rows) noexcept {
  for (int k = 0; k < count; ++k) {
    auto mean = dp_.raw_means().col(k);
    v.mat(mean);
    v.i64(dp_.raw_samples()(k));
  }
  for (int k = 0; k < count; ++k) {
    Expert& e = experts_[k];
    visit_hyper(v, e.hyper);
    v.mat(e.Z);
    v.mat(e.P);
    v.mat(e.H);
    v.f64(e.const_term);
    v.mat(e.alpha);
    v.mat(e.Cvar);
    v.mat(e.Z_scaled);
    v.mat(e.Z_scaled_sq);
    v.mat(e.inverse_lengthscale);
    v.flag(e.has_posterior);
    v.i64(e.samples_seen);
    v.f64(e.last_free_energy);
  }
  // The reservoir: its configured capacity (unused rows are zero; the count was validated before
  // this is read).
  auto xr = Xr_.leftCols(reservoir_rows);
  auto yr = Yr_.leftCols(reservoir_rows);
  v.mat(xr);
  v.mat(yr);
  global_.visit(v);  // v8
}

template <int D, int M, int R, int K, int MaxBatch>
bool OgpoeModel<D, M, R, K, MaxBatch>::valid_fit(const ExpertFitOptions& o) noexcept {
  return o.lengthscale_lower > 0.0 && o.lengthscale_lower < o.lengthscale_upper &&
         o.signal_variance_lower > 0.0 && o.signal_variance_lower < o.signal_variance_upper &&
         o.noise_variance_lower > 0.0 && o.noise_variance_lower < o.noise_variance_upper &&
         o.log_prior_std >= 0.0 && o.inducing_margin >= 0.0 && o.jitter_relative >= 0.0 &&
         o.max_iterations >= 0 && o.max_evaluations >= 0 && o.factr >= 0.0 && o.pgtol >= 0.0 &&
         o.forgetting > 0.0 && o.forgetting <= 1.0;
}

template <int D, int M, int R, int K, int MaxBatch>
bool OgpoeModel<D, M, R, K, MaxBatch>::valid_config(const Config& c) noexcept {
  if (!(c.lambda > 0.0) || !std::isfinite(c.lambda)) return false;
  if (c.fusion_nearest < 0 || c.shared_hyper_after_samples < 0 || c.frozen_max_iterations < 0)
    return false;
  if (!(c.lambda_lengthscales >= 0.0) || !std::isfinite(c.lambda_lengthscales)) return false;
  if (c.reservoir_fit_evaluations < 1 || c.reservoir_refits < -1 || c.reservoir_rows < 2)
    return false;
  if (!(c.novelty_variance >= 0.0 && c.novelty_variance <= 1.0)) return false;
  if (!(c.global_gate >= 0.0) || !std::isfinite(c.global_gate) || c.global_rebuild_samples < 0)
    return false;
  if (c.capacity_policy != CapacityPolicy::Nearest &&
      c.capacity_policy != CapacityPolicy::GrowRadius)
    return false;
  if (!(c.fit.forgetting > 0.0 && c.fit.forgetting <= 1.0)) return false;
  for (int d = 0; d < D; ++d)
    if (!(c.input_scale(d) > 0.0) || !std::isfinite(c.input_scale(d)) ||
        !std::isfinite(c.input_offset(d)))
      return false;
  return true;
}

template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::write_all(wire::Writer& w) const noexcept {
  // The visitors take references (one list for every direction); writing changes nothing.
  OgpoeModel& self = const_cast<OgpoeModel&>(*this);
  WriteVisitor v{w};
  const std::uint32_t head[7] = {kMagic,
                                 kVersion,
                                 static_cast<std::uint32_t>(D),
                                 static_cast<std::uint32_t>(M),
                                 static_cast<std::uint32_t>(R),
                                 static_cast<std::uint32_t>(K),
                                 static_cast<std::uint32_t>(MaxBatch)};
  for (const std::uint32_t h : head) v.w.u32(h);
  const int count = dp_.count();
  v.w.i32(count);
  visit_scalars(v, self.cfg_, self.fit_, self.frozen_fit_, self.shared_hyper_, self.hyper_frozen_,
                self.counters_);
  self.visit_clusters(v, count, reservoir_capacity(self.cfg_));
  w = v.w;
}

template <int D, int M, int R, int K, int MaxBatch>
std::size_t OgpoeModel<D, M, R, K, MaxBatch>::serialized_size() const noexcept {
  wire::Writer w{nullptr, 0};
  write_all(w);
  return w.pos + 4;
}

template <int D, int M, int R, int K, int MaxBatch>
std::size_t OgpoeModel<D, M, R, K, MaxBatch>::serialize(std::uint8_t* buffer,
                                                        std::size_t capacity) const noexcept {
  const std::size_t need = serialized_size();
  if (buffer == nullptr || capacity < need) return 0;
  wire::Writer w{buffer, 0};
  write_all(w);
  w.u32(crc32(buffer, w.pos));
  return w.pos;
}

template <int D, int M, int R, int K, int MaxBatch>
Status OgpoeModel<D, M, R, K, MaxBatch>::deserialize(const std::uint8_t* buffer,
                                                     std::size_t size) noexcept {
  constexpr std::size_t kHeader = 8 * 4;
  if (buffer == nullptr || size < kHeader + 4) return Status::CorruptData;
  const std::size_t body = size - 4;
  wire::Reader trailer{buffer, size, body, true};
  if (crc32(buffer, body) != trailer.u32()) return Status::CorruptData;
  wire::Reader r{buffer, body, 0, true};
  std::uint32_t head[7] = {};
  for (std::uint32_t& h : head) h = r.u32();
  if (head[0] != kMagic || head[1] != kVersion) return Status::CorruptData;
  if (head[2] != static_cast<std::uint32_t>(D) || head[3] != static_cast<std::uint32_t>(M) ||
      head[4] != static_cast<std::uint32_t>(R) || head[5] != static_cast<std::uint32_t>(K) ||
      head[6] != static_cast<std::uint32_t>(MaxBatch))
    return Status::InvalidArgument;
  const int count = r.i32();
  if (count < 0 || count > K) return Status::CorruptData;
  const std::size_t scalars_at = r.pos;

  // Dry run: scalars into copies (validated as a whole), clusters and experts read, not stored.
  Config cfg = cfg_;
  ExpertFitOptions fit, frozen;
  GpHyperparameters<D> shared;
  bool hyper_frozen = false;
  Counters counters;
  LoadVisitor check{r, true};
  visit_scalars(check, cfg, fit, frozen, shared, hyper_frozen, counters);
  if (!check.r.ok || cfg.reservoir_rows < 2) return Status::CorruptData;
  check.store = false;
  visit_clusters(check, count, reservoir_capacity(cfg));
  if (!check.r.ok || check.r.pos != body) return Status::CorruptData;
  if (cfg.shared_hyper_from_reservoir && hyper_fit_ == nullptr) return Status::InvalidArgument;
  if (!valid_config(cfg) || !valid_fit(cfg.fit) || !valid_fit(fit) ||
      (hyper_frozen && !valid_fit(frozen)))
    return Status::CorruptData;
  if (counters.reservoir_fill > reservoir_capacity(cfg) ||
      counters.reservoir_fill > counters.reservoir_seen || counters.fit_outstanding > 2)
    return Status::CorruptData;

  // Load: the same fields again, now into the model (cannot fail: the bytes were just read).
  LoadVisitor load{wire::Reader{buffer, body, scalars_at, true}, true};
  const MeanFunction<D, R> keep_mean = cfg_.mean_function;
  const MeanFunction<D, R> keep_snapshot_mean = cfg_.snapshot_mean_function;
  const int keep_nearest = cfg_.fusion_nearest;
  visit_scalars(load, cfg_, fit_, frozen_fit_, shared_hyper_, hyper_frozen_, counters_);
  visit_clusters(load, count, reservoir_capacity(cfg));
  if (counters_.fit_outstanding == 2) {
    // A global rebuild lived in the writer's workspace: request it again at the next batch.
    counters_.fit_outstanding = 0;
    counters_.next_global_rebuild = counters_.samples;
  } else if (counters_.fit_outstanding != 0) {
    // The job lived in the writer's workspace, not in the blob: request it again at the next batch.
    counters_.fit_outstanding = 0;
    counters_.next_refit = counters_.samples;
    if (counters_.refits > 0) --counters_.refits;
  }
  cfg_.mean_function = keep_mean;
  cfg_.snapshot_mean_function = keep_snapshot_mean;
  cfg_.fusion_nearest = keep_nearest;
  for (int k = count; k < K; ++k) {
    dp_.raw_means().col(k).setZero();
    dp_.raw_samples()(k) = 0;
  }
  dp_.set_count(count);
  inv_scale_ = cfg_.input_scale.cwiseInverse();
  metric_ = inverse_squared_lengthscales(shared_hyper_);
  for (int k = 0; k < count; ++k) predictors_[k].load(experts_[k]);
  global_.restore();  // m was validated in the dry run
  return Status::Ok;
}

}  // namespace ogpoe
