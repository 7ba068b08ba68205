// The OGPoE model (OGPoE paper, Section III, Fig. 1): online DP-means partitioning of the
// (scaled) input space, one streaming sparse GP expert per cluster, generalized product of experts
// fusion. Compile-time capacities: input dimension D, inducing points M, outputs R, at most K
// experts, at most MaxBatch samples per batch. sizeof(OgpoeModel) is the memory bill; nothing is
// allocated after construction. See docs/model.md.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "ogpoe/model/crc32.hpp"
#include "ogpoe/model/defaults.hpp"
#include "ogpoe/model/dp_means.hpp"
#include "ogpoe/model/fusion.hpp"
#include "ogpoe/model/wire.hpp"
#include "ogpoe/sparse_gp/expert.hpp"
#include "ogpoe/sparse_gp/expert_trainer.hpp"
#include "ogpoe/sparse_gp/global_expert.hpp"
#include "ogpoe/sparse_gp/predictor.hpp"
#include "ogpoe/sparse_gp/reservoir_fit.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe {

/// What happens to a sample that would open a cluster beyond the expert capacity
/// (docs/model.md, "Capacity policy").
enum class CapacityPolicy {
  Nearest,     ///< it joins the nearest cluster (a capacity hit); the radius never changes
  GrowRadius,  ///< the opening radius grows as the capacity fills: x sqrt(2) each time the free
               ///< capacity halves, so the last free slots go to ever coarser clusters
};

/// The model's configuration. Its defaults are **the default configuration** (issue 14,
/// docs/model.md "The default configuration"): what a user gets without tuning anything beyond
/// the input scaling. lambda 1.5 with a radius that grows as the capacity fills and novelty splits,
/// theta shared by all experts from exact-GP fits on a 400-row reservoir of the stream (at
/// min(50 D, 1,000) samples and each doubling, off the update path: the caller runs them, see
/// reservoir_fit_deferred; retraining the experts while the reservoir still holds the whole
/// stream), closed-form expert updates (no L-BFGS-B), gPoE over the 3 nearest experts. It needs
/// the caller's fit workspace (OgpoeModel::attach_hyper_fit). paper() is the paper's algorithm
/// (theta and Z learnt by L-BFGS-B at every update, gPoE over all experts, no workspace).
template <int D, int R>
struct OgpoeConfig {
  /// The paper's algorithm as specified (Section III): every knob below at its "off" value, theta
  /// and Z optimised at every update (ExpertFitOptions' defaults), lambda 1 until set.
  static OgpoeConfig paper() noexcept {
    OgpoeConfig c;
    c.lambda = 1.0;
    c.fit = ExpertFitOptions{};
    c.fusion_nearest = 0;
    c.shared_hyper_after_samples = 0;
    c.capacity_policy = CapacityPolicy::Nearest;
    c.shared_hyper_from_reservoir = false;
    c.reservoir_rows = 100;
    c.reservoir_fit_deferred = false;
    c.reservoir_retrain = false;
    c.novelty_variance = 0.0;
    c.global_expert = false;
    return c;
  }
  /// The default's warm-up: 50 samples per input dimension, at most 1,000 (W of the first fit).
  static constexpr std::int64_t kDefaultWarmUp = default_warm_up(D);

  double lambda = 1.5;  ///< DP-means radius in scaled input units
  DpMeansRule rule = DpMeansRule::Radius;
  FusionRule fusion = FusionRule::GPoE;
  /// Fixed input scaling x_scaled = (x - offset) / scale, per dimension: every distance DP-means
  /// compares with lambda depends on it (joint ranges or a calibration set, never the first batch).
  Eigen::Matrix<double, D, 1> input_offset = Eigen::Matrix<double, D, 1>::Zero();
  Eigen::Matrix<double, D, 1> input_scale = Eigen::Matrix<double, D, 1>::Ones();
  /// lengthscale_upper is capped at 2 lambda (the paper). The default: no L-BFGS-B iterations
  /// (greedy Z, q(u) in closed form; theta comes from the reservoir fits).
  ExpertFitOptions fit = [] {
    ExpertFitOptions o;
    o.max_iterations = 0;
    return o;
  }();
  bool lengthscale_bound_from_lambda = true;
  int max_experts = 0;  ///< run-time cap on the number of experts (0: the capacity K)
  bool auto_initial_hyperparameters = true;  ///< from the initial batch (docs/model.md)
  GpHyperparameters<D> initial_hyper;        ///< used when auto_initial_hyperparameters is false
  MeanFunction<D, R> mean_function;          ///< hybrid mode, in data units (not serialised)
  /// The mean function exported snapshots carry (export_snapshot), when it is active: the
  /// instance of the thread that predicts from the snapshots. A mean function with state (e.g.
  /// a solver's warm start behind `context`) must not be shared by the training thread and the
  /// RT loop; inactive (the default) means snapshots carry `mean_function` itself, which is
  /// right only for a stateless one. Not serialised.
  MeanFunction<D, R> snapshot_mean_function;
  /// Fuse only the n experts whose cluster means are nearest x (0: all of them, the paper). A
  /// prediction setting like mean_function: not serialised, kept as configured on a load.
  int fusion_nearest = 3;
  /// Hyperparameter schedule. 0 (the paper): every update optimises theta and Z. W > 0: updates
  /// optimise theta (and Z) only until the model has seen W samples; then theta is frozen and
  /// shared: every expert takes the theta of the expert that has seen the most samples (the
  /// online bound of Bui et al. 2017 re-weighs an expert's old posterior under the new theta at
  /// its next update, as it does whenever theta moves), and later updates run at most
  /// frozen_max_iterations L-BFGS-B iterations on Z (0: the greedy selection only, then q(u) in
  /// closed form). docs/model.md, "Shared hyperparameters".
  std::int64_t shared_hyper_after_samples = kDefaultWarmUp;
  int frozen_max_iterations = 0;
  /// > 0: once theta is shared and frozen, DP-means measures distances in units of the shared
  /// lengthscales, d^2 = sum_d ((x_d - mu_d) / l_d)^2, and opens a cluster beyond this radius
  /// (docs/model.md, "Partition in the kernel's metric"). 0: lambda in scaled input units always.
  double lambda_lengthscales = 0.0;
  CapacityPolicy capacity_policy = CapacityPolicy::GrowRadius;
  /// With shared_hyper_after_samples = W > 0: the shared theta is fitted (exact GP marginal
  /// likelihood, sparse_gp/exact_hyper_fit.hpp) on a uniform random sample of reservoir_rows rows
  /// of the whole stream so far, kept in fixed memory (reservoir sampling), at W samples and again
  /// each time the sample count doubles, instead of being taken from the expert with the most
  /// samples (docs/model.md, "Shared hyperparameters from a reservoir"). Experts adopt a new theta
  /// at their next update. The fit's workspace is the caller's (OgpoeModel::attach_hyper_fit).
  /// Under forgetting (fit.forgetting < 1) the reservoir is the window of the latest
  /// ceil(4 / (1 - forgetting)) samples instead (docs/model.md, "The reservoir under forgetting").
  bool shared_hyper_from_reservoir = true;
  /// NLML evaluations of one reservoir fit, and how many refits follow the first (-1: one each
  /// time the sample count doubles, for ever).
  int reservoir_fit_evaluations = 40;
  int reservoir_refits = -1;
  /// Rows of the reservoir, at least 2; more than the shape's kReservoir means kReservoir. The fit
  /// costs O(rows^3) per evaluation (about 12 ms at 400 rows, D 21; docs/results/robots.md).
  int reservoir_rows = 400;
  /// false: a due reservoir fit runs inside add_batch(). true: add_batch() only sets the fit up in
  /// the attached workspace and says so (BatchReport::hyper_fit_requested); the caller runs
  /// HyperFit::run(), on any thread, and hands the result back with adopt_hyper_fit() between
  /// batches. No further fit is requested until then (docs/model.md, "The fit off the update
  /// path").
  bool reservoir_fit_deferred = true;
  /// With shared_hyper_from_reservoir: a fit adopted while the reservoir still holds every sample
  /// seen (W <= reservoir_rows, and the doublings up to it) retrains every expert from those
  /// samples under the new theta instead of re-weighing its summary (docs/model.md, "Retraining
  /// from a complete reservoir"). Nothing has been summarised yet, so no expert keeps a posterior
  /// learnt under the start theta or an earlier fit's. false: experts take a new theta at their
  /// next update, re-weighing their old posterior (Bui et al. 2017).
  bool reservoir_retrain = true;
  /// > 0: a sample within the radius also opens a cluster when the nearest cluster's expert (as
  /// it stood before the batch) is this unsure there: latent variance > novelty_variance x its
  /// prior variance (docs/model.md, "Novelty splits"). A coarse lambda then cannot leave one
  /// expert with M inducing points for a region it cannot represent. Novelty splits use at most
  /// half the capacity. 0: the radius alone (the paper).
  double novelty_variance = 0.1;
  /// With shared_hyper_from_reservoir: a global expert (sparse_gp/global_expert.hpp, docs/model.md
  /// "The global expert") over the whole input space, with its own theta from the same reservoir
  /// fit (without the 2 lambda lengthscale cap), fused with the nearest experts by the same rule.
  /// Active from the first reservoir fit on.
  bool global_expert = true;
  /// The global expert's weight in the fusion is multiplied by (min_i V_i / s_i)^global_gate over
  /// the local experts asked (docs/math.md eq. F1): it defers to a local expert that knows its
  /// region and takes over where none does. 0: no gate (plain gPoE member). The default 0.25 is
  /// the smallest gate measured that loses nothing anywhere: docs/results/robots.md.
  double global_gate = 0.25;
  /// Between two fits, the global expert is rebuilt under its theta from the reservoir as it is
  /// then, every this many samples (a job like a fit: BatchReport::hyper_fit_requested; 29 ms of
  /// the job's thread at G = 256, D = 21). 0: only with the fits, at W and each doubling. The
  /// default W / 4 (250 at D = 21): docs/results/robots.md, "The global expert".
  std::int64_t global_rebuild_samples = default_global_rebuild(D);
};

/// The opening radius under CapacityPolicy::GrowRadius with `count` of `limit` clusters in use:
/// radius * 2^(j/2), j = floor(log2(limit / (limit - count))) (docs/model.md eq. C1).
inline double grown_radius(double radius, int count, int limit) noexcept {
  if (count >= limit) return std::numeric_limits<double>::infinity();
  int j = 0;
  for (long free = limit - count; 2 * free <= limit; free *= 2) ++j;
  double r = radius;
  for (int i = 0; i < j / 2; ++i) r *= 2.0;
  return (j % 2) != 0 ? r * 1.4142135623730951 : r;
}

/// What one add_batch did.
struct BatchReport {
  int experts_before = 0;
  int experts_after = 0;
  int experts_updated = 0;
  int failed_updates = 0;
  Status first_failure = Status::Ok;  ///< why the first failed expert update failed
  int capacity_hits = 0;
  int iterations = 0;  ///< summed over the experts updated
  int evaluations = 0;
  double free_energy = 0;  ///< summed over the experts updated
  /// A reservoir fit was set up in the attached workspace (OgpoeConfig::reservoir_fit_deferred):
  /// run it, then adopt_hyper_fit().
  bool hyper_fit_requested = false;
};

template <int D, int M, int R, int K, int MaxBatch>
class OgpoeModel {
 public:
  static_assert(K >= 1 && MaxBatch >= 1, "capacities must be positive");
  static constexpr int kInputDim = D;
  static constexpr int kOutputDim = R;
  static constexpr int kInducing = M;
  static constexpr int kMaxExperts = K;
  static constexpr int kMaxBatch = MaxBatch;
  /// The most rows of the reservoir that shared_hyper_from_reservoir fits theta on (exact GP:
  /// O(n^3)); OgpoeConfig::reservoir_rows chooses how many are used.
  static constexpr int kReservoir = MaxBatch < 100 ? MaxBatch : 400;
  using Expert = SparseGpExpert<D, M, R>;
  using Config = OgpoeConfig<D, R>;
  using Input = Eigen::Matrix<double, D, 1>;
  /// The global expert's inducing capacity (model/defaults.hpp).
  static constexpr int kGlobalInducing = default_global_inducing(D, kReservoir);
  /// The reservoir fit's workspace and job (sparse_gp/reservoir_fit.hpp): two kReservoir^2 arrays
  /// of doubles (2.6 MB at 400 rows), a solver of the expert trainer's size and the global
  /// expert's builder (three kGlobalInducing^2 arrays and its selection's factor: 2.7 MB at
  /// G = 256), so it is not part of every model but owned by the caller (attach_hyper_fit).
  using HyperFit =
      ReservoirFit<D, R, kReservoir, ExpertTrainer<D, M, R, MaxBatch>::kVars, kGlobalInducing>;
  using Prediction = FusedPrediction<R>;
  using GlobalCache = GlobalPredictor<D, kGlobalInducing, R>;

  /// Everything a real-time reader needs to predict: trivially copyable (plain arrays), fixed
  /// size, so the runtime can hand it between threads as bytes.
  struct Snapshot {
    int count;
    std::int64_t version;
    FusionRule fusion;
    int fusion_nearest;
    double lambda;
    double offset[static_cast<std::size_t>(D)];
    double inv_scale[static_cast<std::size_t>(D)];
    MeanFunction<D, R> mean_function;
    double means[static_cast<std::size_t>(D * K)];
    GpPredictor<D, M, R> experts[static_cast<std::size_t>(K)];
    GlobalCache global;  ///< count 0: none
    double global_gate;

    Prediction predict_fused(const double* x, FusionRule rule) const noexcept {
      return fused_predict(experts, means, count, &global, global_gate, rule, fusion_nearest,
                           lambda, offset, inv_scale, mean_function, x);
    }
    /// The runtime's Learner interface: R means and R predictive variances (latent + noise).
    bool predict(const double* x, double* mean, double* variance) const noexcept {
      if (count == 0) return false;
      const Prediction p = predict_fused(x, fusion);
      for (int r = 0; r < R; ++r) {
        mean[r] = p.mean(r);
        variance[r] = p.variance();
      }
      return true;
    }
  };

  OgpoeModel() noexcept {
    static_assert(std::is_trivially_copyable_v<Snapshot>, "the snapshot is handed over as bytes");
    apply(Config{});  // the default; add_batch() refuses it until a fit workspace is attached
  }

  /// Sets the configuration; only before the first batch (InvalidArgument afterwards, when a
  /// value is out of range, or for shared_hyper_from_reservoir without an attached workspace).
  Status configure(const Config& c) noexcept;

  /// The workspace of the reservoir fit (shared_hyper_from_reservoir), owned by the caller and
  /// used by add_batch() (inline fits), by its run() (deferred fits, on any thread) and by
  /// adopt_hyper_fit(); attach it before configure() or deserialize(). Models used one
  /// at a time may share one. A copy of the model shares its workspace.
  void attach_hyper_fit(HyperFit* fit) noexcept { hyper_fit_ = fit; }

  /// Adopts the result of the requested reservoir fit (OgpoeConfig::reservoir_fit_deferred) once
  /// HyperFit::run() has finished: the shared theta that experts take at their next update.
  /// InvalidArgument when no fit is outstanding or it has not run; the fit's own failure
  /// (OptimizerFailed) keeps the current theta and counts as a failed update.
  Status adopt_hyper_fit() noexcept;
  /// A requested reservoir fit has not been adopted yet.
  bool hyper_fit_outstanding() const noexcept { return counters_.fit_outstanding != 0; }
  const Config& config() const noexcept { return cfg_; }
  /// Initial inducing inputs of the first expert (D x M column-major, data units), instead of the
  /// greedy selection from the first batch. Only before the first batch.
  Status set_initial_inducing(const double* Z) noexcept {
    if (dp_.count() > 0) return Status::InvalidArgument;
    for (int j = 0; j < M; ++j) initial_Z_.col(j) = scale_input(Z + j * D);
    if (!initial_Z_.allFinite()) return Status::NonFiniteInput;
    has_initial_Z_ = true;
    return Status::Ok;
  }
  /// The prediction rule can change at any time (it does not affect training).
  void set_fusion(FusionRule f) noexcept { cfg_.fusion = f; }
  /// Fuse only the n nearest experts (0: all); any time, like set_fusion. Negative n is ignored.
  void set_fusion_nearest(int n) noexcept {
    if (n >= 0) cfg_.fusion_nearest = n;
  }
  void set_mean_function(const MeanFunction<D, R>& m) noexcept { cfg_.mean_function = m; }

  /// Learns from a batch: X column-major D x n, Y column-major R x n, data units. The first batch
  /// initialises the first cluster and expert. A batch with a NaN/Inf, or n outside
  /// [1, MaxBatch], is rejected whole and changes nothing; so does a failed first batch, and every
  /// batch of a reservoir configuration (the default) before attach_hyper_fit() (InvalidArgument).
  /// With reservoir_fit_deferred (the default) a batch may set a fit up instead of running it:
  /// when report->hyper_fit_requested, run the workspace's run() (any thread) and then
  /// adopt_hyper_fit() before a later batch; until then theta stays as it is.
  /// Later batches return Ok, or PartialUpdate when some experts' updates failed: the partition,
  /// the counters and every other expert then did learn the batch, and each failed expert kept
  /// its previous posterior (report->failed_updates, report->first_failure).
  Status add_batch(const double* X, const double* Y, int n, BatchReport* report = nullptr) noexcept;

  /// Fused prediction at x (data units) with the configured rule, or with `rule`.
  Prediction predict(const double* x) const noexcept { return predict(x, cfg_.fusion); }
  Prediction predict(const double* x, FusionRule rule) const noexcept;
  /// One expert's prediction at x (data units): for the best-single-expert comparison.
  GpPrediction<R> predict_expert(int k, const double* x) const noexcept {
    const Input xs = scale_input(x);
    GpPrediction<R> p = experts_[k].predict(xs);
    add_mean(x, p.mean);
    return p;
  }
  /// The global expert (OgpoeConfig::global_expert): inactive until the first reservoir fit.
  const GlobalCache& global_expert() const noexcept { return global_; }
  /// Its prediction at x (data units), the prior while it is inactive.
  GpPrediction<R> predict_global(const double* x) const noexcept {
    GpPrediction<R> p = global_.predict(scale_input(x));
    add_mean(x, p.mean);
    return p;
  }

  void export_snapshot(Snapshot& s) const noexcept;

  int experts() const noexcept { return dp_.count(); }
  const Expert& expert(int k) const noexcept { return experts_[k]; }
  Input cluster_mean(int k) const noexcept { return dp_.mean(k); }
  /// Samples cluster k received (every assigned sample counts, learned or not).
  std::int64_t cluster_samples(int k) const noexcept { return dp_.samples(k); }
  /// True once the shared-hyperparameter schedule has frozen theta (Config::
  /// shared_hyper_after_samples); then shared_hyperparameters() is every updated expert's theta.
  bool hyperparameters_frozen() const noexcept { return hyper_frozen_; }
  const GpHyperparameters<D>& shared_hyperparameters() const noexcept { return shared_hyper_; }
  std::int64_t capacity_hits() const noexcept { return counters_.capacity_hits; }
  std::int64_t rejected_batches() const noexcept { return counters_.rejected_batches; }
  std::int64_t failed_updates() const noexcept { return counters_.failed_updates; }
  std::int64_t batches() const noexcept { return counters_.batches; }
  std::int64_t samples() const noexcept { return counters_.samples; }

  // --- Serialisation (docs/model.md): header, explicit little-endian fields, CRC-32 trailer.
  static constexpr std::uint32_t kMagic = 0x4550474fu;  // "OGPE"
  /// 2: shared-hyperparameter schedule state; 3: ExpertFitOptions::forgetting; 4: the portable
  /// wire format (model/wire.hpp: explicit fields, no padding, validated enums and flags, 64-bit
  /// counters, only the used cluster means); 5: issue 14's options (lambda_lengthscales,
  /// capacity_policy, the reservoir and its state, novelty_variance, optimize_inducing);
  /// 6: reservoir_rows, and the reservoir's configured rows only; 7: reservoir_retrain; 8: the
  /// global expert (its flag and state). Older blobs are rejected as CorruptData.
  static constexpr std::uint32_t kVersion = 8;

  std::size_t serialized_size() const noexcept;
  /// Writes the model into buffer; returns the bytes written, 0 when capacity is too small.
  std::size_t serialize(std::uint8_t* buffer, std::size_t capacity) const noexcept;
  /// Replaces the model by a serialised one; all-or-nothing (CorruptData / InvalidArgument leave
  /// the model unchanged): the whole blob is parsed and validated before anything is written.
  /// The hybrid mean function and fusion_nearest are not serialised: they are kept as configured.
  Status deserialize(const std::uint8_t* buffer, std::size_t size) noexcept;

  /// The shared training workspace (exposed for benchmarks).
  ExpertTrainer<D, M, R, MaxBatch>& trainer() noexcept { return trainer_; }

 private:
  struct Counters {
    std::int64_t capacity_hits = 0;
    std::int64_t rejected_batches = 0;
    std::int64_t failed_updates = 0;
    std::int64_t batches = 0;
    std::int64_t samples = 0;
    // The reservoir of shared_hyper_from_reservoir: rows offered, rows held, the generator's
    // state, and the sample count of the next theta refit.
    std::int64_t reservoir_seen = 0;
    std::int64_t reservoir_fill = 0;
    std::int64_t reservoir_rng = 0x2545F4914F6CDD1D;
    std::int64_t next_refit = 0;
    std::int64_t refits = 0;               ///< reservoir fits done
    std::int64_t fit_outstanding = 0;      ///< 1: a fit, 2: a global rebuild, set up, not adopted
    std::int64_t next_global_rebuild = 0;  ///< sample count of the next global-only job
  };
  // The serialised fields, one list for every direction (wire::Writer, the validating dry run,
  // the loading pass): keeps writer and reader in step.
  struct WriteVisitor;
  struct LoadVisitor;
  template <class V>
  static void visit_scalars(V& v, Config& cfg, ExpertFitOptions& fit, ExpertFitOptions& frozen,
                            GpHyperparameters<D>& shared, bool& hyper_frozen,
                            Counters& counters) noexcept;
  template <class V>
  static void visit_fit(V& v, ExpertFitOptions& o) noexcept;
  template <class V>
  static void visit_hyper(V& v, GpHyperparameters<D>& h) noexcept;
  template <class V>
  void visit_clusters(V& v, int count, int reservoir_rows) noexcept;
  static bool valid_config(const Config& c) noexcept;
  static bool valid_fit(const ExpertFitOptions& o) noexcept;
  void write_all(wire::Writer& w) const noexcept;

  Status reject() noexcept {
    ++counters_.rejected_batches;
    return Status::NonFiniteInput;
  }

  Input scale_input(const double* x) const noexcept {
    return (Eigen::Map<const Input>(x) - cfg_.input_offset).cwiseProduct(inv_scale_);
  }
  void add_mean(const double* x, Eigen::Matrix<double, R, 1>& mean) const noexcept {
    if (!cfg_.mean_function.active()) return;
    double m[static_cast<std::size_t>(R)];
    cfg_.mean_function.evaluate(x, m);
    for (int r = 0; r < R; ++r) mean(r) += m[r];
  }

  static Prediction fused_predict(const GpPredictor<D, M, R>* predictors, const double* means,
                                  int count, const GlobalCache* global, double global_gate,
                                  FusionRule rule, int nearest, double lambda, const double* offset,
                                  const double* inv_scale, const MeanFunction<D, R>& mean_fn,
                                  const double* x) noexcept;

  Status apply(const Config& c) noexcept;
  void scale_batch(const double* X, const double* Y, int n) noexcept;
  void initial_hyperparameters(Expert& e, int n) const noexcept;
  Status initialise(int n, BatchReport& rep) noexcept;
  Status learn(int n, BatchReport& rep) noexcept;
  void freeze_shared_hyperparameters(BatchReport* rep) noexcept;
  void request_hyper_fit(BatchReport* rep) noexcept;
  void request_global_rebuild(BatchReport* rep) noexcept;
  void start_job(int kind, BatchReport* rep) noexcept;
  GpHyperparameters<D> global_theta() const noexcept {
    GpHyperparameters<D> h;
    h.kernel.log_sf2 = global_.log_sf2;
    for (int d = 0; d < D; ++d) h.kernel.log_ell(d) = global_.log_ell[d];
    h.log_sn2 = global_.log_sn2;
    return h;
  }
  void share_and_freeze(const GpHyperparameters<D>& theta) noexcept;
  bool reservoir_complete() const noexcept {
    return counters_.reservoir_seen == counters_.reservoir_fill && counters_.reservoir_fill > 0;
  }
  void retrain_from_reservoir() noexcept;
  void offer_to_reservoir(int n) noexcept;
  int nearest_among(const Input& x, int count, double& d2) const noexcept;
  /// The reservoir's rows: reservoir_rows, at most kReservoir; with forgetting gamma < 1 also at
  /// most the window 4 / (1 - gamma) (docs/model.md, "The reservoir under forgetting").
  static int reservoir_capacity(const Config& c) noexcept {
    int rows = c.reservoir_rows < kReservoir ? c.reservoir_rows : kReservoir;
    if (c.fit.forgetting < 1.0) {
      const double window = std::ceil(4.0 / (1.0 - c.fit.forgetting));
      if (window < rows) rows = window < 2.0 ? 2 : static_cast<int>(window);
    }
    return rows;
  }
  static Input inverse_squared_lengthscales(const GpHyperparameters<D>& h) noexcept {
    return (-2.0 * h.kernel.log_ell.array()).exp().matrix();
  }

  Config cfg_;
  ExpertFitOptions fit_;
  ExpertFitOptions frozen_fit_;  ///< after the shared-hyperparameter warm-up
  GpHyperparameters<D> shared_hyper_;
  Input metric_ = Input::Ones();  ///< 1 / l^2 of the shared theta (lambda_lengthscales)
  bool hyper_frozen_ = false;
  Input inv_scale_ = Input::Ones();
  DpMeans<D, K> dp_;
  Expert experts_[static_cast<std::size_t>(K)];
  GpPredictor<D, M, R> predictors_[static_cast<std::size_t>(K)];
  GlobalCache global_;
  ExpertTrainer<D, M, R, MaxBatch> trainer_;
  Eigen::Matrix<double, D, MaxBatch> Xs_, Xb_;
  Eigen::Matrix<double, R, MaxBatch> Ys_, Yb_;
  int assign_[static_cast<std::size_t>(MaxBatch)] = {};
  // Reservoir sample of the stream (scaled inputs, residual targets): shared_hyper_from_reservoir.
  Eigen::Matrix<double, D, kReservoir> Xr_ = Eigen::Matrix<double, D, kReservoir>::Zero();
  Eigen::Matrix<double, R, kReservoir> Yr_ = Eigen::Matrix<double, R, kReservoir>::Zero();
  HyperFit* hyper_fit_ = nullptr;  ///< the caller's (attach_hyper_fit)
  int reservoir_cluster_[static_cast<std::size_t>(kReservoir)] = {};  ///< retraining's assignment
  Eigen::Matrix<double, D, M> initial_Z_ = Eigen::Matrix<double, D, M>::Zero();
  bool has_initial_Z_ = false;
  Counters counters_;
};

// --- Out-of-line members (not implicitly inline): `extern template class OgpoeModel<...>` in
// ogpoe/precompiled.hpp keeps the shipped shapes out of every other translation unit.

template <int D, int M, int R, int K, int MaxBatch>
Status OgpoeModel<D, M, R, K, MaxBatch>::configure(const Config& c) noexcept {
  if (dp_.count() > 0 || !valid_config(c)) return Status::InvalidArgument;
  if (c.shared_hyper_from_reservoir && hyper_fit_ == nullptr) return Status::InvalidArgument;
  return apply(c);
}

template <int D, int M, int R, int K, int MaxBatch>
Status OgpoeModel<D, M, R, K, MaxBatch>::apply(const Config& c) noexcept {
  ExpertFitOptions fit = c.fit;
  if (c.lengthscale_bound_from_lambda)
    fit.lengthscale_upper = std::fmin(fit.lengthscale_upper, 2.0 * c.lambda);
  if (!(fit.lengthscale_lower < fit.lengthscale_upper)) return Status::InvalidArgument;
  cfg_ = c;
  fit_ = fit;
  inv_scale_ = c.input_scale.cwiseInverse();
  return Status::Ok;
}

template <int D, int M, int R, int K, int MaxBatch>
Status OgpoeModel<D, M, R, K, MaxBatch>::add_batch(const double* X, const double* Y, int n,
                                                   BatchReport* report) noexcept {
  BatchReport local;
  BatchReport& rep = report != nullptr ? *report : local;
  rep = BatchReport{};
  rep.experts_before = dp_.count();
  // n outside the capacity, or a reservoir configuration (the default) without its workspace.
  if (n < 1 || n > MaxBatch || (cfg_.shared_hyper_from_reservoir && hyper_fit_ == nullptr)) {
    ++counters_.rejected_batches;
    return Status::InvalidArgument;
  }
  for (int i = 0; i < n * D; ++i)
    if (!std::isfinite(X[i])) return reject();
  for (int i = 0; i < n * R; ++i)
    if (!std::isfinite(Y[i])) return reject();
  scale_batch(X, Y, n);
  const Status st = dp_.count() == 0 ? initialise(n, rep) : learn(n, rep);
  rep.experts_after = dp_.count();
  if (model_changed(st)) ++counters_.batches;
  return st;
}

template <int D, int M, int R, int K, int MaxBatch>
typename OgpoeModel<D, M, R, K, MaxBatch>::Prediction OgpoeModel<D, M, R, K, MaxBatch>::predict(
    const double* x, FusionRule rule) const noexcept {
  return fused_predict(predictors_, dp_.means().data(), dp_.count(), &global_, cfg_.global_gate,
                       rule, cfg_.fusion_nearest, cfg_.lambda, cfg_.input_offset.data(),
                       inv_scale_.data(), cfg_.mean_function, x);
}

template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::export_snapshot(Snapshot& s) const noexcept {
  s.count = dp_.count();
  s.version = counters_.batches;
  s.fusion = cfg_.fusion;
  s.fusion_nearest = cfg_.fusion_nearest;
  s.lambda = cfg_.lambda;
  Eigen::Map<Input>{s.offset} = cfg_.input_offset;
  Eigen::Map<Input>{s.inv_scale} = inv_scale_;
  s.mean_function =
      cfg_.snapshot_mean_function.active() ? cfg_.snapshot_mean_function : cfg_.mean_function;
  Eigen::Map<Eigen::Matrix<double, D, K>>{s.means} = dp_.means();
  for (int k = 0; k < dp_.count(); ++k) s.experts[k] = predictors_[k];
  s.global = global_;
  s.global_gate = cfg_.global_gate;
}

template <int D, int M, int R, int K, int MaxBatch>
typename OgpoeModel<D, M, R, K, MaxBatch>::Prediction
OgpoeModel<D, M, R, K, MaxBatch>::fused_predict(
    const GpPredictor<D, M, R>* predictors, const double* means_data, int count,
    const GlobalCache* global, double global_gate, FusionRule rule, int nearest, double lambda,
    const double* offset_data, const double* inv_scale_data, const MeanFunction<D, R>& mean_fn,
    const double* x) noexcept {
  const Eigen::Map<const Eigen::Matrix<double, D, K>> means(means_data);
  const Eigen::Map<const Input> offset(offset_data);
  const Eigen::Map<const Input> inv_scale(inv_scale_data);
  const Input xs = (Eigen::Map<const Input>(x) - offset).cwiseProduct(inv_scale);
  ExpertOpinion<R> ops[static_cast<std::size_t>(K) + 1];  // + the global expert
  // Which experts are asked: all, or the `nearest` ones by distance to their cluster mean (an
  // insertion sort into the first n slots: O(K n), and only n experts pay the O(M^2) predict).
  // ops[i].squared_distance doubles as the sort key (keeps the real-time stack frame small).
  int idx[static_cast<std::size_t>(K)];
  const int n = nearest > 0 && nearest < count ? nearest : count;
  int used = 0;
  for (int k = 0; k < count; ++k) {
    const double d = (means.col(k) - xs).squaredNorm();
    if (n == count) {
      idx[used] = k;
      ops[used++].squared_distance = d;
      continue;
    }
    if (used == n && !(d < ops[n - 1].squared_distance)) continue;
    int j = used < n ? used++ : n - 1;
    for (; j > 0 && d < ops[j - 1].squared_distance; --j) {
      idx[j] = idx[j - 1];
      ops[j].squared_distance = ops[j - 1].squared_distance;
    }
    idx[j] = k;
    ops[j].squared_distance = d;
  }
  for (int i = 0; i < used; ++i) {
    const GpPrediction<R> p = predictors[idx[i]].predict(xs);
    ops[i].mean = p.mean;
    ops[i].latent_variance = p.latent_variance;
    ops[i].prior_variance = p.prior_variance;
    ops[i].noise_variance = p.noise_variance;
  }
  // The global expert joins the weighted rules (gPoE, PoE, BCM, rBCM); NLE and MoE are rules
  // over the clusters and leave it out (and do not pay its O(G^2) predict).
  const bool weighted = rule != FusionRule::NLE && rule != FusionRule::MoE;
  if (weighted && global != nullptr && global->active() && used > 0) {
    const GpPrediction<R> p = global->predict(xs);
    ExpertOpinion<R>& o = ops[used];
    o.mean = p.mean;
    o.latent_variance = p.latent_variance;
    o.prior_variance = p.prior_variance;
    o.noise_variance = p.noise_variance;
    o.squared_distance = std::numeric_limits<double>::infinity();
    // Gate (eq. F1): the global expert's weight times (min_i V_i / s_i)^gate over the local
    // experts asked, so it speaks where the local ones do not know and defers where they do.
    double r = 1.0;
    for (int i = 0; i < used; ++i) r = std::fmin(r, ops[i].latent_variance / ops[i].prior_variance);
    o.weight = global_gate > 0.0 ? std::pow(r, global_gate) : 1.0;
    ++used;
  }
  Prediction out = fuse(ops, used, rule, lambda);
  if (mean_fn.active()) {
    double m[static_cast<std::size_t>(R)];
    mean_fn.evaluate(x, m);
    for (int r = 0; r < R; ++r) out.mean(r) += m[r];
  }
  return out;
}

// Scaled inputs and residual targets (y - m(x)) of the batch.
template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::scale_batch(const double* X, const double* Y,
                                                   int n) noexcept {
  for (int i = 0; i < n; ++i) {
    Xs_.col(i) = scale_input(X + i * D);
    double m[static_cast<std::size_t>(R)] = {};
    cfg_.mean_function.evaluate(X + i * D, m);
    for (int r = 0; r < R; ++r) Ys_(r, i) = Y[i * R + r] - m[r];
  }
}

template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::initial_hyperparameters(Expert& e, int n) const noexcept {
  if (!cfg_.auto_initial_hyperparameters) {
    e.hyper = cfg_.initial_hyper;
    return;
  }
  // sf2: the batch's target variance; l = lambda (a cluster radius), at most 2 sqrt(D) (a few
  // typical distances between standardised inputs: a huge lambda, i.e. one expert, must not
  // start from a constant function); sn2 = sf2 / 100.
  const Eigen::Matrix<double, R, 1> mu = Ys_.leftCols(n).rowwise().mean();
  double var = 0.0;
  for (int i = 0; i < n; ++i) var += (Ys_.col(i) - mu).squaredNorm();
  var = n > 1 ? var / (static_cast<double>(n - 1) * R) : 1.0;
  const double sf2 =
      std::fmin(std::fmax(var, fit_.signal_variance_lower), fit_.signal_variance_upper);
  e.hyper.kernel.log_sf2 = std::log(sf2);
  const double radius = std::fmin(cfg_.lambda, 2.0 * std::sqrt(static_cast<double>(D)));
  const double ell = std::fmin(std::fmax(radius, fit_.lengthscale_lower), fit_.lengthscale_upper);
  e.hyper.kernel.log_ell.setConstant(std::log(ell));
  const double sn2 =
      std::fmin(std::fmax(0.01 * sf2, fit_.noise_variance_lower), fit_.noise_variance_upper);
  e.hyper.log_sn2 = std::log(sn2);
}

template <int D, int M, int R, int K, int MaxBatch>
Status OgpoeModel<D, M, R, K, MaxBatch>::initialise(int n, BatchReport& rep) noexcept {
  Expert& e = experts_[0];
  e = Expert{};
  initial_hyperparameters(e, n);
  ExpertFitOptions first = fit_;
  if (has_initial_Z_) {
    e.Z = initial_Z_;
    first.keep_initial_inducing = true;
  }
  ExpertUpdateReport ur;
  const Status st = trainer_.update(e, Xs_.data(), Ys_.data(), n, first, &ur);
  if (st != Status::Ok) {
    ++counters_.failed_updates;
    rep.failed_updates = 1;
    rep.first_failure = st;
    return st;
  }
  const int k = dp_.open(Xs_.col(0));
  dp_.absorb(k, Xs_.leftCols(n).rowwise().sum(), n);  // mu_1 = mean of the initial samples
  predictors_[0].load(e);
  counters_.samples += n;
  offer_to_reservoir(n);
  rep.experts_updated = 1;
  rep.iterations = ur.iterations;
  rep.evaluations = ur.evaluations;
  rep.free_energy = ur.free_energy;
  return Status::Ok;
}

template <int D, int M, int R, int K, int MaxBatch>
Status OgpoeModel<D, M, R, K, MaxBatch>::learn(int n, BatchReport& rep) noexcept {
  if (cfg_.shared_hyper_after_samples > 0 && !hyper_frozen_ &&
      counters_.samples >= cfg_.shared_hyper_after_samples)
    freeze_shared_hyperparameters(&rep);
  else if (hyper_frozen_ && cfg_.shared_hyper_from_reservoir &&
           counters_.samples >= counters_.next_refit && counters_.fit_outstanding == 0)
    request_hyper_fit(&rep);
  else if (hyper_frozen_ && cfg_.shared_hyper_from_reservoir && cfg_.global_expert &&
           cfg_.global_rebuild_samples > 0 && global_.active() &&
           counters_.samples >= counters_.next_global_rebuild && counters_.fit_outstanding == 0)
    request_global_rebuild(&rep);
  const ExpertFitOptions& options = hyper_frozen_ ? frozen_fit_ : fit_;
  const int existing = dp_.count();
  // 1. Partition (eq. 7): means are fixed during the batch; new clusters start at their sample.
  const bool kernel_metric = hyper_frozen_ && cfg_.lambda_lengthscales > 0.0;
  const double radius = kernel_metric ? cfg_.lambda_lengthscales : cfg_.lambda;
  const int limit = cfg_.max_experts > 0 && cfg_.max_experts < K ? cfg_.max_experts : K;
  const bool grow = cfg_.capacity_policy == CapacityPolicy::GrowRadius;
  for (int i = 0; i < n; ++i) {
    double d2 = 0.0;
    int k = kernel_metric ? dp_.nearest(Xs_.col(i), metric_, d2) : dp_.nearest(Xs_.col(i), d2);
    const double r =
        grow && dp_.count() < limit ? grown_radius(radius, dp_.count(), limit) : radius;
    bool opens = dp_.opens_cluster(d2, r, cfg_.rule);
    if (!opens && cfg_.novelty_variance > 0.0 && k < existing && 2 * dp_.count() < limit &&
        predictors_[k].has_posterior) {
      const GpPrediction<R> p = predictors_[k].predict(Xs_.col(i));
      opens = p.latent_variance > cfg_.novelty_variance * p.prior_variance;
    }
    if (opens) {
      const int opened = dp_.count() < limit ? dp_.open(Xs_.col(i)) : -1;
      if (opened >= 0) {
        // Start from the nearest pre-existing expert's posterior (Section III-A).
        double pd = 0.0;
        const int parent = nearest_among(Xs_.col(i), existing, pd);
        experts_[opened] = experts_[parent];
        k = opened;
      } else {
        ++counters_.capacity_hits;
        ++rep.capacity_hits;
      }
    }
    assign_[i] = k;
  }
  // 2. Train every expert that received samples, on its own samples.
  Status first_failure = Status::Ok;
  for (int k = 0; k < dp_.count(); ++k) {
    int m = 0;
    Input sum = Input::Zero();
    for (int i = 0; i < n; ++i) {
      if (assign_[i] != k) continue;
      Xb_.col(m) = Xs_.col(i);
      Yb_.col(m) = Ys_.col(i);
      sum += Xs_.col(i);
      ++m;
    }
    if (m == 0) continue;
    ExpertUpdateReport ur;
    const GpHyperparameters<D> before = experts_[k].hyper;
    if (hyper_frozen_) experts_[k].hyper = shared_hyper_;
    const Status st = trainer_.update(experts_[k], Xb_.data(), Yb_.data(), m, options, &ur);
    if (st != Status::Ok) experts_[k].hyper = before;  // a failed update changes nothing
    ++rep.experts_updated;
    rep.iterations += ur.iterations;
    rep.evaluations += ur.evaluations;
    if (st != Status::Ok) {
      ++counters_.failed_updates;
      ++rep.failed_updates;
      if (first_failure == Status::Ok) first_failure = st;
      if (rep.first_failure == Status::Ok) rep.first_failure = st;
    } else {
      rep.free_energy += ur.free_energy;
    }
    predictors_[k].load(experts_[k]);
    // 3. Running mean over every sample the cluster received (a new cluster has 0 so far).
    dp_.absorb(k, sum, m);
  }
  counters_.samples += n;
  offer_to_reservoir(n);
  // The model changed either way (partition, counters, the experts that did learn): the caller
  // must publish it, so a failure of some experts is not reported as "nothing changed".
  return first_failure == Status::Ok ? Status::Ok : Status::PartialUpdate;
}

// End of the warm-up: theta of the expert with the most samples becomes everyone's. It is
// installed in an expert at that expert's next update (until then its cache, which predicts,
// stays consistent with the theta it was computed with).
template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::freeze_shared_hyperparameters(BatchReport* rep) noexcept {
  int best = 0;
  for (int k = 1; k < dp_.count(); ++k)
    if (experts_[k].samples_seen > experts_[best].samples_seen) best = k;
  share_and_freeze(experts_[best].hyper);
  if (cfg_.shared_hyper_from_reservoir) request_hyper_fit(rep);
}

template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::share_and_freeze(
    const GpHyperparameters<D>& theta) noexcept {
  shared_hyper_ = theta;
  frozen_fit_ = fit_;
  frozen_fit_.freeze_hyperparameters = true;
  frozen_fit_.max_iterations = cfg_.frozen_max_iterations;
  metric_ = inverse_squared_lengthscales(shared_hyper_);
  hyper_frozen_ = true;
}

// Theta from the reservoir (docs/math.md 7, eqs. H1-H3): the exact GP's marginal likelihood on
// the uniform sample of the stream, from two starts, set up in the caller's workspace; run here,
// or by the caller when deferred. A failed fit keeps the current theta.
template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::request_hyper_fit(BatchReport* rep) noexcept {
  counters_.next_refit = 2 * counters_.samples;
  if (cfg_.reservoir_refits >= 0 && ++counters_.refits > cfg_.reservoir_refits + 1) {
    counters_.next_refit = std::numeric_limits<std::int64_t>::max();
    return;
  }
  const int n = static_cast<int>(counters_.reservoir_fill);
  if (n < 2) return;
  // The bounds are the experts' (fit_): with lengthscale_bound_from_lambda the paper's
  // l <= 2 lambda cap holds for this theta too, since the experts that use it model balls of
  // radius lambda (an uncapped fit gives irrelevant inputs l in the hundreds). Measured at 400 rows
  // it is a trade: every tau 1 gains (real SARCOS 0.00137 capped against 0.00151, payload 0.076
  // against 0.123), every tau 4 loses (Panda 0.087 against 0.056), and no set is then worse than
  // `robust` by more than 11 % (docs/results/robots.md). The cold start: sf2 the sample's variance,
  // l = sqrt(D) (a typical distance between standardised inputs, at most the bound), sn2 = sf2 /
  // 100; the warm start: the current shared theta.
  ExpertFitOptions bounds = cfg_.fit;
  bounds.lengthscale_upper = fit_.lengthscale_upper;
  const Eigen::Matrix<double, R, 1> mu = Yr_.leftCols(n).rowwise().mean();
  const double var = (Yr_.leftCols(n).colwise() - mu).squaredNorm() / (static_cast<double>(n) * R);
  GpHyperparameters<D> cold;
  const double sf2 =
      std::fmin(std::fmax(var, cfg_.fit.signal_variance_lower), cfg_.fit.signal_variance_upper);
  cold.kernel.log_sf2 = std::log(sf2);
  cold.kernel.log_ell.setConstant(
      std::log(std::fmin(std::sqrt(static_cast<double>(D)), bounds.lengthscale_upper)));
  cold.log_sn2 = std::log(std::fmin(std::fmax(0.01 * sf2, cfg_.fit.noise_variance_lower),
                                    cfg_.fit.noise_variance_upper));
  HyperFit& job = *hyper_fit_;  // configure() and deserialize() checked it is attached
  if (job.set_up(Xr_.data(), Yr_.data(), n, cold, shared_hyper_, bounds,
                 cfg_.reservoir_fit_evaluations) != Status::Ok)
    return;
  // The global expert's theta: the configured bounds without the 2 lambda cap (it models the
  // whole map, whose lengthscales on a smooth robot far exceed a cluster's radius).
  if (cfg_.global_expert) {
    job.want_global(global_.active() ? global_theta() : cold, cfg_.fit);
    counters_.next_global_rebuild = counters_.samples + cfg_.global_rebuild_samples;
  }
  start_job(1, rep);
}

// A job set up in the workspace (1: a fit, 2: a global rebuild) is the caller's to run when the
// fits are deferred; otherwise it runs and is adopted here.
template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::start_job(int kind, BatchReport* rep) noexcept {
  counters_.fit_outstanding = kind;
  if (cfg_.reservoir_fit_deferred) {
    if (rep != nullptr) rep->hyper_fit_requested = true;
    return;
  }
  hyper_fit_->run();
  adopt_hyper_fit();
}

// The global expert rebuilt under its theta on the reservoir as it is now (between two fits;
// docs/model.md, "The global expert"): a job like a fit, served and adopted the same way.
template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::request_global_rebuild(BatchReport* rep) noexcept {
  counters_.next_global_rebuild = counters_.samples + cfg_.global_rebuild_samples;
  const int n = static_cast<int>(counters_.reservoir_fill);
  HyperFit& job = *hyper_fit_;
  if (n < 2 || job.set_up(Xr_.data(), Yr_.data(), n, shared_hyper_, shared_hyper_, cfg_.fit,
                          cfg_.reservoir_fit_evaluations) != Status::Ok)
    return;
  job.want_global_only(global_theta(), cfg_.fit);
  start_job(2, rep);
}

template <int D, int M, int R, int K, int MaxBatch>
Status OgpoeModel<D, M, R, K, MaxBatch>::adopt_hyper_fit() noexcept {
  if (counters_.fit_outstanding == 0 || hyper_fit_ == nullptr || !hyper_fit_->done())
    return Status::InvalidArgument;
  const bool global_only = counters_.fit_outstanding == 2;
  counters_.fit_outstanding = 0;
  if (global_only) {
    if (hyper_fit_->global_status() == Status::Ok)
      global_ = hyper_fit_->global();
    else
      ++counters_.failed_updates;
    return hyper_fit_->global_status();
  }
  if (hyper_fit_->status() != Status::Ok) {
    ++counters_.failed_updates;
    return hyper_fit_->status();
  }
  shared_hyper_ = hyper_fit_->result();
  metric_ = inverse_squared_lengthscales(shared_hyper_);
  if (cfg_.reservoir_retrain && reservoir_complete()) retrain_from_reservoir();
  // The global expert the job built on the reservoir; a failure keeps the previous one.
  if (cfg_.global_expert && hyper_fit_->global_wanted()) {
    if (hyper_fit_->global_status() == Status::Ok)
      global_ = hyper_fit_->global();
    else
      ++counters_.failed_updates;  // the shared theta is adopted either way
  }
  return Status::Ok;
}

// Retraining from a complete reservoir (docs/model.md): it still holds every sample seen, in
// stream order, so each expert is trained again from scratch, under the shared theta, on the
// samples nearest its cluster mean (the partition's assignment up to the drift of the means), in
// stream order and in batches of at most MaxBatch: greedy Z and the closed-form q(u) of the frozen
// fit. The old posterior was learnt under another theta and summarised; the samples were not. An
// expert that gets no sample, or whose retraining fails, keeps its posterior (it takes the new
// theta at its next update, as every expert does).
template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::retrain_from_reservoir() noexcept {
  const int rows = static_cast<int>(counters_.reservoir_fill);
  const int count = dp_.count();
  double d2 = 0.0;
  for (int j = 0; j < rows; ++j) reservoir_cluster_[j] = nearest_among(Xr_.col(j), count, d2);
  for (int k = 0; k < count; ++k) {
    Expert& e = experts_[k];
    const Expert before = e;
    bool fresh = true, failed = false;
    int m = 0;
    for (int j = 0; j <= rows && !failed; ++j) {
      if (j < rows) {
        if (reservoir_cluster_[j] != k) continue;
        Xb_.col(m) = Xr_.col(j);
        Yb_.col(m) = Yr_.col(j);
        ++m;
      }
      if (m == 0 || (m < MaxBatch && j < rows)) continue;
      if (fresh) {
        e = Expert{};
        e.hyper = shared_hyper_;
        fresh = false;
      }
      failed = trainer_.update(e, Xb_.data(), Yb_.data(), m, frozen_fit_, nullptr) != Status::Ok;
      m = 0;
    }
    if (fresh) continue;  // no sample of the reservoir is nearest this cluster
    if (failed) {
      e = before;
      ++counters_.failed_updates;
      continue;
    }
    e.samples_seen = before.samples_seen;
    predictors_[k].load(e);
  }
}

// Algorithm R (Vitter 1985) over the scaled batch: after it, the reservoir is a uniform sample
// without replacement of every row offered. splitmix64 draws the slots (deterministic, so a
// resumed model continues exactly). Under forgetting (gamma < 1) it is a window instead: the
// latest reservoir_capacity() rows, the oldest replaced first, so that the fits and the global
// expert forget a changed map as the experts do (docs/model.md, "The reservoir under forgetting").
template <int D, int M, int R, int K, int MaxBatch>
void OgpoeModel<D, M, R, K, MaxBatch>::offer_to_reservoir(int n) noexcept {
  if (!cfg_.shared_hyper_from_reservoir) return;
  const std::int64_t capacity = reservoir_capacity(cfg_);
  const bool window = cfg_.fit.forgetting < 1.0;
  for (int i = 0; i < n; ++i) {
    std::int64_t slot = window ? counters_.reservoir_seen % capacity : counters_.reservoir_seen;
    if (slot >= capacity) {
      std::uint64_t z = static_cast<std::uint64_t>(counters_.reservoir_rng) + 0x9E3779B97F4A7C15ull;
      counters_.reservoir_rng = static_cast<std::int64_t>(z);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      z ^= z >> 31;
      slot =
          static_cast<std::int64_t>(z % static_cast<std::uint64_t>(counters_.reservoir_seen + 1));
    }
    ++counters_.reservoir_seen;
    if (slot >= capacity) continue;
    Xr_.col(static_cast<Eigen::Index>(slot)) = Xs_.col(i);
    Yr_.col(static_cast<Eigen::Index>(slot)) = Ys_.col(i);
    if (counters_.reservoir_fill < capacity) ++counters_.reservoir_fill;
  }
}

template <int D, int M, int R, int K, int MaxBatch>
int OgpoeModel<D, M, R, K, MaxBatch>::nearest_among(const Input& x, int count,
                                                    double& d2) const noexcept {
  int best = 0;
  d2 = (dp_.mean(0) - x).squaredNorm();
  for (int k = 1; k < count; ++k) {
    const double d = (dp_.mean(k) - x).squaredNorm();
    if (d < d2) {
      d2 = d;
      best = k;
    }
  }
  return best;
}

}  // namespace ogpoe

#include "ogpoe/model/model_serialization.hpp"
