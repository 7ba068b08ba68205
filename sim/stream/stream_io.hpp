// ogpoe-stream: command line, CSV input, statistics and JSON output (everything but the model).
#pragma once

#include <string>
#include <vector>

inline constexpr int kGlobalRebuildUnset = -2147483647 - 1;

struct StreamArgs {
  std::string train, test, inducing, predictions;
  int dim = 0;
  std::vector<int> targets;  // 1-based columns
  int M = 0;
  double lambda = 0.0;
  int batch = 0;
  int init = -1;  // default 2M
  int kmax = -1;  // default: the built-in capacity
  bool standardize = false;
  std::string fusion = "gpoe";
  int max_iter = -1;
  bool freeze_z = false, freeze_hyper = false;
  std::vector<double> hyper;  // SF2, L1..LD, SN2 (data units)
  bool prequential = false;
  long seed = 0;
  bool quiet = false;
  // Additions for differential checks (issue 17) and the shared variant; defaults = unchanged.
  double jitter = -1.0;    ///< --jitter: relative jitter on K_uu (default: the library's 1e-6)
  int max_evals = -1;      ///< --max-evals: bound evaluations per update (default: the library's)
  int shared_after = 0;    ///< --shared-after W: theta shared and frozen after W samples
  int frozen_iter = 0;     ///< --frozen-iter I: Z iterations once theta is shared and frozen
  int fusion_nearest = 0;  ///< --fusion-nearest n: fuse only the n nearest experts (0: all)
  // Issue 14's robustness options (docs/model.md, docs/math.md 7); defaults = unchanged.
  bool grow_radius = false;           ///< --capacity-policy grow (default nearest)
  double lambda_lengthscales = 0.0;   ///< --lambda-lengthscales L: partition in shared-l units
  bool hyper_from_reservoir = false;  ///< --hyper-from-reservoir: shared theta from a reservoir
  int reservoir_rows = 0;             ///< --reservoir-rows N: its rows (2-400; 0: 100, or 400)
  bool defer_fit = false;             ///< --defer-fit: the reservoir fit outside the update
  bool retrain = false;    ///< --retrain: a fit while the reservoir holds the stream retrains
  double novelty = 0.0;    ///< --novelty V: novelty splits at V x prior variance
  double prior_std = 0.0;  ///< --prior-std S: priors on log theta (ExpertFitOptions::log_prior_std)
  double forgetting = 1.0;  ///< --forgetting G in (0, 1]: per-sample forgetting
  bool greedy_z = false;    ///< --greedy-z: L-BFGS-B moves theta only
  int global = -1;  ///< --global on|off: the global expert (-1 unset: on in the default only)
  double global_gate = 0.25;  ///< --global-gate P: OgpoeConfig::global_gate
  /// --global-rebuild N: OgpoeConfig::global_rebuild_samples (unset: W / 4)
  int global_rebuild = kGlobalRebuildUnset;
  /// --config default (without --config: OgpoeConfig's defaults, docs/stream.md: reservoir with
  /// --shared-after min(50 D, 1000) and --retrain), paper (the paper's algorithm, every flag as
  /// given), robust (issue 14's: lambda 1.5 unless given, --shared-after 1000, --fusion-nearest 3,
  /// --capacity-policy grow, --novelty 0.1 unless given) or reservoir (robust with
  /// --hyper-from-reservoir, --reservoir-rows 400 unless given, --defer-fit and --max-iter 0
  /// unless given).
  std::string config = "default";
};

/// Column-major numeric tables: inputs (dim x n) and targets (R x n).
struct StreamData {
  std::vector<double> train_x, train_y, test_x, test_y;
  int n_train = 0, n_test = 0, R = 0;
  std::vector<double> inducing;  // dim x M, when --inducing
};

/// Parses argv; on error returns false with a one-line message in `error`.
bool parse_stream_args(int argc, char** argv, StreamArgs& args, std::string& error, bool& help);
const char* stream_usage();

/// Reads a header-less numeric CSV into rows; errors name the file and the 1-based line.
bool read_csv(const std::string& path, std::vector<std::vector<double>>& rows, std::string& error);
/// Loads train/test (and inducing) files according to args.
bool load_stream_data(const StreamArgs& args, StreamData& data, std::string& error);

struct Summary {
  double median = 0.0, p99 = 0.0, max = 0.0;
};
Summary summarize(std::vector<double> values);
std::string json_array(const std::vector<double>& v);
std::string json_summary(const Summary& s);
