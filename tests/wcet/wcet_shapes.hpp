// The shapes the WCET evidence is measured at (docs/wcet.md): the paper's SARCOS experts (D=21,
// M=50, R=1) and the CTR experts (D=6, M=25, R=3), each with K = kMaxExperts experts configured
// and filled, batches of kBatch samples in the shipped capacity kBatchCapacity. rt_path.cpp holds
// the real-time entry points as separate, non-inlined functions so that callgrind can count them
// and -fstack-usage can bound their frames (the library code they call is compiled, with
// -fstack-usage too, in ogpoe::shapes); fixtures.cpp builds deterministic models to run them on.
#pragma once

#include <Eigen/Core>

#include "ogpoe/lbfgsb.hpp"
#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/shapes/21x50x1x200.hpp"  // compiled in ogpoe::shapes (with -fstack-usage)
#include "ogpoe/shapes/6x25x3x200.hpp"
#include "ogpoe/sparse_gp/expert.hpp"
#include "ogpoe/sparse_gp/expert_trainer.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe::wcet {

inline constexpr int kMaxExperts = 16;      ///< K: configured maximum and filled in every fixture
inline constexpr int kBatch = 100;          ///< N: the training batch of the issue's targets
inline constexpr int kBatchCapacity = 200;  ///< MaxBatch: the shipped shapes' (ogpoe::shapes)

inline constexpr int kSarcosD = 21, kSarcosM = 50, kSarcosR = 1;
inline constexpr int kCtrD = 6, kCtrM = 25, kCtrR = 3;

using SarcosModel = OgpoeModel<kSarcosD, kSarcosM, kSarcosR, kMaxExperts, kBatchCapacity>;
using CtrModel = OgpoeModel<kCtrD, kCtrM, kCtrR, kMaxExperts, kBatchCapacity>;
using SarcosExpert = SparseGpExpert<kSarcosD, kSarcosM, kSarcosR>;
using SarcosBound = OnlineBound<kSarcosD, kSarcosM, kSarcosR, kBatchCapacity>;
using SarcosTrainer = ExpertTrainer<kSarcosD, kSarcosM, kSarcosR, kBatchCapacity>;
inline constexpr int kSarcosVars = SarcosTrainer::kVars;  // 1073
using SarcosLbfgsb = Lbfgsb<kSarcosVars>;
using SarcosVec = Eigen::Matrix<double, kSarcosVars, 1>;

/// -F/(nR) of the online bound over x = (log sf2, log l, log sn2, vec Z), as ExpertTrainer
/// minimises it (without the optional log-priors). `hook` (may be null) is called with
/// phase 0 on entry and 1 on exit of every evaluation: the harness timestamps there to separate
/// the optimiser's own work from the objective's.
struct SarcosObjective {
  SarcosBound* bound = nullptr;
  double jitter_relative = 1e-6;
  double scale = 1.0;
  void (*hook)(void* context, int phase) = nullptr;
  void* context = nullptr;
  GpHyperparameters<kSarcosD> theta;
  Eigen::Matrix<double, kSarcosD, kSarcosM> Z;
  SarcosBound::Gradient grad;
  double operator()(const SarcosVec& x, SarcosVec& g) noexcept;
};

// --- Real-time / training entry points (rt_path.cpp, compiled with -fstack-usage).
bool predict_sarcos(const SarcosModel::Snapshot& s, const double* x, double* mean,
                    double* variance) noexcept;
bool predict_ctr(const CtrModel::Snapshot& s, const double* x, double* mean,
                 double* variance) noexcept;
bool evaluate_bound_sarcos(SarcosBound& bound, const GpHyperparameters<kSarcosD>& theta,
                           const Eigen::Matrix<double, kSarcosD, kSarcosM>& Z, double jitter,
                           double& F, SarcosBound::Gradient* grad) noexcept;
Status update_sarcos(SarcosTrainer& trainer, SarcosExpert& expert, const double* X, const double* Y,
                     int n, const ExpertFitOptions& options, ExpertUpdateReport* report) noexcept;
LbfgsbResult minimize_sarcos(SarcosLbfgsb& optimizer, SarcosObjective& objective, SarcosVec& x,
                             const SarcosVec& lower, const SarcosVec& upper,
                             const LbfgsbOptions& options) noexcept;

// --- Deterministic fixtures (fixtures.cpp). Expert k is trained on one batch of kBatch samples
// around its own centre (centres 3 apart, lambda = 1), so every model holds exactly kMaxExperts
// experts. `max_iterations` caps each fixture update (the measured updates use their own cap).
Status build_sarcos_model(SarcosModel& model, int max_iterations) noexcept;
Status build_ctr_model(CtrModel& model, int max_iterations) noexcept;
/// Query inputs near the clusters' data (count x D, column-major D x count).
void sarcos_queries(double* X, int count) noexcept;
void ctr_queries(double* X, int count) noexcept;
/// A batch of kBatch samples near cluster `k` (X: D x kBatch, Y: R x kBatch), independent of the
/// one expert k was trained on (`seed` varies it).
void sarcos_batch(int k, unsigned seed, double* X, double* Y) noexcept;
/// Loads expert 0's posterior as the old posterior of `bound`, with a fresh batch near cluster 0:
/// the worst-case (online) branch of the bound.
Status prepare_online_bound(const SarcosModel& model, SarcosBound& bound) noexcept;

}  // namespace ogpoe::wcet
