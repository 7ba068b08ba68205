// The CTR experiments of the OGPoE paper (Section V) on the simulated robot of sim/ctr:
//  - free space: 50 near-home samples, then the 600-point workspace trajectory twice; before each
//    move the analytical (Cosserat), learned (OGPoE) and hybrid (OGPoE on the Cosserat residual)
//    models predict the tip for the commanded configuration, then both GP models train on the EM
//    measurement of the reached tip;
//  - dynamic load: the triangle path twice, an obstacle cutting one corner on the first pass only.
// Two drivers run them: through the runtime (ctr_runtime.hpp: RT loop, training worker, snapshot
// triple buffer, HAL over the simulated CiA 402 drives and NDI tracker; lock-step by default,
// wall-clock real time on request) and, as a cross-check, the models called directly (one
// measurement per step, batch of 1). Both fill the same Result.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "data_mean.hpp"

#include "ogpoe/ctr/design.hpp"

namespace ogpoe::ctr::experiments {

inline constexpr int kModels = 3;  // analytical, learned, hybrid
inline constexpr const char* kModelNames[kModels] = {"analytical", "learned", "hybrid"};

/// Fit settings of one GP model; each value that is unset (NaN / negative) keeps the shared
/// setting of ExperimentOptions or the library default. ExperimentOptions::learned_fit and
/// hybrid_fit configure the two GP models separately (docs/results/ctr.md, the load sweep).
struct ModelFitOverrides {
  double lambda = -1;                     ///< DP-means radius (default: ExperimentOptions::lambda)
  double signal_variance_upper_mm2 = -1;  ///< default: ExperimentOptions's
  double noise_variance_lower_mm2 = -1;   ///< the noise floor (default: ExperimentOptions)
  double noise_variance_upper_mm2 = -1;   ///< default: ExperimentOptions
  double lengthscale_lower = -1;          ///< scaled input units (library default 1e-3)
  double lengthscale_upper = -1;          ///< scaled input units (the model caps it at 2 lambda)
  double log_prior_std = -1;              ///< weak log-hyperparameter priors (library: off)
  int max_iterations = -1;                ///< default: ExperimentOptions::max_iterations
  long shared_hyper_after_samples = -1;   ///< OgpoeConfig's schedule (library: 0, off)
  int frozen_max_iterations = -1;         ///< OgpoeConfig's (library: 0)
  int fusion_nearest = -1;                ///< OgpoeConfig's (library: 0, all experts)
  double forgetting = -1;                 ///< per sample, (0, 1]; default: ExperimentOptions
  int global_expert = -1;  ///< OgpoeConfig::global_expert, 0 / 1 (unset: the config's)
};

struct ExperimentOptions {
  /// false: both GP models run the paper's algorithm (OgpoeConfig::paper()) with the settings
  /// below. true (`--config default`): the library's default (OgpoeConfig{}: theta from reservoir
  /// fits, the global expert, docs/model.md) with only what the rig knows: the input scaling, the
  /// tracker's noise bounds and the signal-variance bound in mm^2; lambda, forgetting and the
  /// L-BFGS-B iterations stay the default's unless given (--lambda, --gp forgetting=...).
  bool library_default = false;
  bool lambda_given = false;  ///< --lambda was given (library_default: else the default's)
  bool max_iterations_given = false;
  double lambda = 3.75;  ///< DP-means radius in scaled joint units (the paper)
  // Fixed input scaling (q - q0) / scale: translations in units of 5 mm, rotations in rad, so the
  // ~30 mm translation ranges and the 2 pi rotation ranges both span ~6 units and lambda = 3.75
  // gives a handful of experts over the workspace (docs/results/ctr.md compares other scalings).
  double beta_scale_m = 5e-3;
  double alpha_scale_rad = 1.0;
  int workspace_points = 600;
  int passes = 2;
  int triangle_points_per_edge = 100;
  std::uint64_t seed = 42;  ///< near-home samples; the EM noise has its own seed
  /// Runtime driver: the simulated tracker's noise seed (0: the tracker's default). Only for
  /// checking that a result does not hinge on one noise draw; the reported runs use the default.
  std::uint64_t tracker_seed = 0;
  /// Prior mean of the learned model (data_mean.hpp). Constant = the paper's variant.
  LearnedMean learned_mean = LearnedMean::Constant;
  /// Upper bound of the experts' signal variance [mm^2] (ExpertFitOptions). The library default
  /// (1e2, for roughly standardised targets) binds for tip residuals of tens of mm about a
  /// constant mean; (31.6 mm)^2 = 1e3 mm^2 is the order of the tip's spread over the workspace.
  double signal_variance_upper_mm2 = 1e3;
  /// Bounds of the experts' noise variance [mm^2 per axis] (library defaults 1e-6 and 10). The
  /// measurement noise is the tracker's, known from its spec: 0.48 mm RMS in 3-D, i.e. sigma^2 =
  /// 0.48^2 / 3 = 0.0768 mm^2 per axis (sim/ctr em_sensor.hpp, sim/devices ndi_tracker.hpp). The
  /// floor keeps a model from trusting a sample more than the sensor allows; the cap (1.17x the
  /// spec, the best of the swept caps) keeps it from explaining a changed load as noise: with the
  /// library's bounds, one-sample updates after the obstacle's removal drove the hybrid expert's
  /// sn2 from 0.09 to the 10 mm^2 bound, so the new measurements were all but ignored and the
  /// loaded pass was un-learned slowly (docs/results/ctr.md, "Un-learning").
  double noise_variance_lower_mm2 = 0.0768;
  double noise_variance_upper_mm2 = 0.09;
  /// Exponential forgetting per sample (ExpertFitOptions::forgetting; library default 1 = off):
  /// 0.98 gives each expert a memory of ~50 samples, so the loaded pass is un-learned within a
  /// few dozen steps of the obstacle's removal; measured over tracker-noise seeds in
  /// docs/results/ctr.md ("A forgetting mechanism"). forgetting=1 (--gp) is the paper's method.
  double forgetting = 0.98;
  // --- runtime driver only (ctr_runtime.hpp) ---
  bool realtime = false;  ///< wall-clock 1 kHz threads (SCHED_FIFO when permitted)
  /// The simulated tracker's latency [ms]: each frame reports the tip as it was this long
  /// before its timestamp. align_tracker_latency: the runtime knows it (tracker_latency_us), so
  /// samples pair each frame with the joints interpolated at its measurement time.
  double tracker_latency_ms = 0.0;
  bool align_tracker_latency = false;
  bool predict_every_tick = true;  ///< learned + hybrid prediction at the measured joints, 1 kHz
  double settle_ms = 20.0;         ///< hold after reaching a point before its measurement counts
  /// L-BFGS-B iterations per update (ExpertFitOptions; library default 30). A 1-sample update
  /// starts from the previous optimum; 20 keeps it within the 3 ms target (docs/results/ctr.md
  /// compares 10-60).
  int max_iterations = 20;
  int points_limit =
      0;  ///< runtime driver: only the first N trajectory points (0 = all; smoke tests)
  ModelFitOverrides learned_fit;  ///< the learned model's own settings (unset: shared)
  ModelFitOverrides hybrid_fit;   ///< the hybrid model's own settings (unset: shared)
};

/// One step of an experiment, all positions in mm (tracker/world frame).
/// The short CI version (tests/experiments, `--quick`).
inline constexpr int kQuickWorkspacePoints = 200;
inline constexpr int kQuickTrianglePointsPerEdge = 30;

struct StepRecord {
  int pass = 0;
  int index = 0;
  double measured_mm[3] = {};
  double true_mm[3] = {};
  double predicted_mm[kModels][3] = {};
  double error_measured_mm[kModels] = {};  ///< |prediction - measurement|
  double error_true_mm[kModels] = {};      ///< |prediction - true tip|
  int experts_learned = 0;
  int experts_hybrid = 0;
  bool in_contact = false;
  double tip_force_n = 0.0;
};

struct ErrorStats {
  double mean = 0, std = 0, max = 0;
  int count = 0;
};
ErrorStats error_stats(const std::vector<double>& v);

struct Timing {
  double update_cpu_mean_ms = 0, update_cpu_max_ms = 0;  ///< thread CPU time of the same
  double update_mean_ms = 0, update_max_ms = 0;    ///< add_batch of one sample (learned model)
  double hybrid_update_mean_ms = 0;                ///< includes the Cosserat mean per sample
  double predict_mean_us = 0, predict_max_us = 0;  ///< learned model prediction
  double hybrid_predict_mean_us = 0;               ///< includes one Cosserat solve
  double analytical_predict_mean_us = 0;
};

/// Order statistics of a set of durations.
struct Quantiles {
  double mean = 0, median = 0, p99 = 0, max = 0;
  long count = 0;
};
Quantiles quantiles(std::vector<double> v);

/// What the runtime driver measured (empty for the direct driver).
struct RuntimeMetrics {
  bool used = false;
  bool realtime = false;
  bool fifo = false;           ///< the RT thread got SCHED_FIFO
  bool memory_locked = false;  ///< mlockall succeeded
  std::string rt_setup;        ///< the runtime's set-up warnings (empty: all granted)
  std::string stop_reason;
  double duration_s = 0;  ///< simulated (lock-step) or wall-clock (real time) run time
  double wall_s = 0;      ///< wall-clock time of the run
  std::uint64_t ticks = 0, overruns = 0;     ///< RT cycles, missed periods (runtime counter)
  std::uint64_t cycles_over_budget = 0;      ///< cycles whose RT work (read..write) took > 1 period
  std::uint64_t cycles_over_budget_cpu = 0;  ///< the same in thread CPU time
  Quantiles cycle_us;                        ///< RT work per cycle, CLOCK_MONOTONIC
  Quantiles cycle_cpu_us;                    ///< RT work per cycle, CLOCK_THREAD_CPUTIME_ID
  Quantiles wake_latency_us;                 ///< real time only: wake-up - deadline
  std::uint64_t late_wakeups = 0;            ///< real time only: wake-ups >= 1 period late
  Quantiles learned_update_ms, learned_update_cpu_ms, hybrid_update_ms, hybrid_update_cpu_ms;
  double updates_per_s = 0;  ///< achieved: learned-model updates / run time
  Quantiles predict_learned_us, predict_hybrid_us, predict_analytical_us;
  std::uint64_t predictions = 0;     ///< per-tick learned+hybrid predictions made by the RT loop
  std::uint64_t learning_ticks = 0;  ///< cycles in the learning state (after initialisation)
  double prediction_rate_hz = 0;     ///< predictions per second of the learning state
  Quantiles model_wait_ms;           ///< sample pushed -> snapshot with it acquired by the RT loop
  std::uint64_t stale_points = 0;    ///< points predicted before the previous sample was learned
  std::uint64_t init_samples = 0, batches = 0, train_failures = 0, samples_dropped = 0;
  std::uint64_t io_errors = 0, rejected_targets = 0;
};

struct Result {
  std::vector<StepRecord> steps;  ///< the trajectory steps (not the 50 initial samples)
  Timing timing;
  RuntimeMetrics runtime;
  int failed_solves = 0;
  int failed_updates = 0;
};

/// The direct (model-only) driver: cross-check of the runtime driver (ctr_runtime.hpp).
Result run_free_space(const ExperimentOptions& o);
Result run_dynamic_load(const ExperimentOptions& o);

/// Errors of one model over the steps of one pass (pass < 0: all), against measured or true tip.
ErrorStats pass_stats(const Result& r, int model, int pass, bool against_true);

/// Recovery after an event at step `from`: once the model's error vs the true tip has exceeded
/// `threshold_mm` (at or after `from`), the steps from `from` until it has stayed below the
/// threshold for `hold` consecutive steps (counted to the first of them). 0 if the error never
/// exceeds the threshold after the event, -1 if it never recovers. With until >= 0, only an
/// exceedance before step `until` counts (the event's own disturbance, not a later one).
int recovery_steps(const Result& r, int model, int from, double threshold_mm, int hold = 5,
                   int until = -1);

/// Writes the per-step CSV read by plot_ctr.py.
bool write_csv(const Result& r, const std::string& path);

}  // namespace ogpoe::ctr::experiments
