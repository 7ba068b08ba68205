// Shared types of the sparse GP expert: hyperparameters, prediction, mean function, fit options.
#pragma once

#include <Eigen/Core>
#include <limits>

#include "ogpoe/se_ard_kernel.hpp"

namespace ogpoe {

/// Hyperparameters theta = (sf2, l_1..l_D, sn2), all as logarithms (eq. 1 of the OGPoE paper).
template <int D>
struct GpHyperparameters {
  SeArdKernel<D> kernel;  ///< log sf2 and log l
  double log_sn2 = -2.0;  ///< log noise variance [log(output unit^2)]

  double noise_variance() const noexcept;
};

template <int D>
double GpHyperparameters<D>::noise_variance() const noexcept {
  return std::exp(log_sn2);
}

/// Prediction of one expert at one input: R means sharing one variance (the R outputs share the
/// kernel, the inducing inputs and the noise, so their posterior variances are equal).
template <int R>
struct GpPrediction {
  Eigen::Matrix<double, R, 1> mean = Eigen::Matrix<double, R, 1>::Zero();
  double latent_variance = 0.0;  ///< V(x) of the latent function
  double prior_variance = 0.0;   ///< k(x, x) = sf2, needed by the GPoE weights
  double noise_variance = 0.0;   ///< sn2; predictive variance of y is latent + noise
};

/// Optional prior mean m(x) (hybrid mode: the GP models y - m(x)). A plain function pointer plus
/// a context pointer: trivially copyable, no allocation. `fn == nullptr` means m(x) = 0.
template <int D, int R>
struct MeanFunction {
  using Fn = void (*)(const double* x /*D*/, double* out /*R*/, const void* context);
  Fn fn = nullptr;
  const void* context = nullptr;

  bool active() const noexcept { return fn != nullptr; }
  void evaluate(const double* x, double* out) const noexcept {
    if (fn != nullptr) {
      fn(x, out, context);
    } else {
      for (int r = 0; r < R; ++r) out[r] = 0.0;
    }
  }
};

/// Options of one online update (sparse_gp/expert_trainer.hpp). Variances are in output units
/// squared and lengthscales in input units; the OGPoE model fills them from lambda and the data
/// scale. docs/math.md section "Fit" explains every default.
struct ExpertFitOptions {
  double lengthscale_lower = 1e-3;
  double lengthscale_upper = std::numeric_limits<double>::infinity();  ///< the paper: 2 lambda
  double signal_variance_lower = 1e-2;
  double signal_variance_upper = 1e2;
  double noise_variance_lower = 1e-6;  ///< the noise floor
  double noise_variance_upper = 1e1;
  /// Standard deviation of the weak Gaussian priors on each log hyperparameter, centred on the
  /// values the expert had before the update (0 disables them). The reservoir fit takes it too,
  /// centred on its cold start (docs/math.md eq. H4).
  double log_prior_std = 0.0;
  /// Inducing inputs are boxed to the data's bounding box widened by this margin [input units].
  double inducing_margin = std::numeric_limits<double>::infinity();
  bool freeze_inducing = false;
  /// Start from the expert's current Z instead of the greedy selection (user-given inducing
  /// inputs, e.g. the stream tool's --inducing, on the first update).
  bool keep_initial_inducing = false;
  bool freeze_hyperparameters = false;
  /// false: L-BFGS-B moves theta only; Z is the greedy selection of the update (old Z and the
  /// batch). Optimising Z online leaves an overconfident posterior that compounds over updates
  /// (docs/math.md 6): with batches of one sample the warm-up alone ruins real SARCOS (nMSE 0.88).
  bool optimize_inducing = true;
  double jitter_relative = 1e-6;  ///< diagonal jitter on K_uu, relative to sf2
  int max_iterations = 30;        ///< L-BFGS-B iteration cap of one update (docs/math.md 6); 0: the
                                  ///< closed form (no optimiser call, docs/math.md 6 "Closed form")
  int max_evaluations = 60;
  double factr = 1e7;
  double pgtol = 1e-5;
  /// Exponential forgetting in (0, 1] per sample (1 = off, the paper's method): before an update
  /// of n samples the old data's pseudo-likelihood is raised to forgetting^n, so the expert's
  /// memory is ~1 / (1 - forgetting) samples (docs/math.md 6). For robots whose map changes. A
  /// model's reservoir then keeps only the latest ceil(4 / (1 - forgetting)) samples.
  double forgetting = 1.0;
};

/// What an update did (for logs, the stream tool and tests).
struct ExpertUpdateReport {
  int iterations = 0;
  int evaluations = 0;
  double free_energy = 0.0;   ///< the bound at the accepted point (nats)
  int optimizer_status = -1;  ///< LbfgsbStatus as int, -1 when no optimisation ran
  double jitter = 0.0;        ///< the relative jitter that was used
};

}  // namespace ogpoe
