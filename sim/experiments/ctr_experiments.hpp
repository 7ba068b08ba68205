// The CTR experiments of the OGPoE paper (Section V) on the simulated robot of sim/ctr:
//  - free space: 50 near-home samples, then the 600-point workspace trajectory twice; before each
//    move the analytical (Cosserat), learned (OGPoE) and hybrid (OGPoE on the Cosserat residual)
//    models predict the tip for the commanded configuration, then both GP models train on the EM
//    measurement of the reached tip;
//  - dynamic load: the triangle path twice, an obstacle cutting one corner on the first pass only.
// Predictions and training run on the learner directly, one measurement per step (batch of 1).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ogpoe/ctr/design.hpp"

namespace ogpoe::ctr::experiments {

inline constexpr int kModels = 3;  // analytical, learned, hybrid
inline constexpr const char* kModelNames[kModels] = {"analytical", "learned", "hybrid"};

struct ExperimentOptions {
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

struct Result {
  std::vector<StepRecord> steps;  ///< the trajectory steps (not the 50 initial samples)
  Timing timing;
  int failed_solves = 0;
  int failed_updates = 0;
};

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
